# Google Benchmark programs: build/bin/mgso_<name>_bench. Speed is reported here, never
# asserted in tests (shared, noisy machines).
mgso_add_benchmark(NAME image SRCS image_bench.cc DEPS mgso::image)
mgso_add_benchmark(NAME odometry SRCS odometry_bench.cc DEPS mgso::odometry mgso::synth)
