// Number formatting and a small DOM helper.

export function h(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs ?? {})) {
    if (value === undefined || value === null || value === false) continue;
    if (key === "class") node.className = value;
    else if (key === "text") node.textContent = value;
    else if (key.startsWith("on")) node.addEventListener(key.slice(2), value);
    else if (key === "style" && typeof value === "object") Object.assign(node.style, value);
    else node.setAttribute(key, value === true ? "" : value);
  }
  for (const child of children.flat()) {
    if (child === undefined || child === null || child === false) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

export const isNumber = (v) => typeof v === "number" && Number.isFinite(v);

export function fmtInt(v) {
  if (!isNumber(v)) return "–";
  return Math.round(v).toLocaleString("en-US");
}

export function fmtNum(v, digits = 2) {
  if (!isNumber(v)) return "–";
  return v.toFixed(digits);
}

// Significant digits, no exponent for ordinary magnitudes.
export function fmtSig(v, digits = 3) {
  if (!isNumber(v)) return "–";
  if (v === 0) return "0";
  const a = Math.abs(v);
  if (a >= 1e5 || a < 1e-4) return v.toExponential(digits - 1);
  const decimals = Math.max(0, digits - 1 - Math.floor(Math.log10(a)));
  return v.toFixed(Math.min(decimals, 8));
}

export function fmtLength(m) {
  if (!isNumber(m)) return "–";
  const a = Math.abs(m);
  if (a < 1e-3) return `${fmtSig(m * 1e6)} µm`;
  if (a < 1) return `${fmtSig(m * 1e3)} mm`;
  return `${fmtSig(m)} m`;
}

export function fmtSeconds(s) {
  if (!isNumber(s)) return "–";
  if (s < 60) return `${fmtSig(s)} s`;
  const minutes = Math.floor(s / 60);
  return `${minutes} min ${(s - 60 * minutes).toFixed(0)} s`;
}

// /run/<path> with each path segment escaped.
export function runUrl(path) {
  return "/run/" + path.split("/").map(encodeURIComponent).join("/");
}
