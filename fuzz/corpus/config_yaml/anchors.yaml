# comment
nested: &n
  scale: 1
mode: ~
value: .inf
