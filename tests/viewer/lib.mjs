// Shared helpers of the viewer's browser tests: processes that are always cleaned up,
// headless Chromium (Debian's /usr/bin/chromium through puppeteer-core from the viewer's
// node_modules), request filtering, console checks and literal-path HTTP requests.
import { spawn } from "node:child_process";
import { createRequire } from "node:module";
import http from "node:http";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
export const WEB_DIR = path.resolve(here, "../../src/mgso/viewer/web");

export function loadPuppeteer() {
  const require = createRequire(path.join(WEB_DIR, "package.json"));
  try {
    return require("puppeteer-core");
  } catch (error) {
    throw new Error(`puppeteer-core not found under ${WEB_DIR}/node_modules (run npm ci there): ${error.message}`);
  }
}

export const CHROMIUM = process.env.MGSO_CHROMIUM || "/usr/bin/chromium";
export const CHROMIUM_ARGS = [
  "--no-sandbox",
  "--disable-gpu",
  "--disable-quic",
  "--no-first-run",
  "--disable-background-networking",
  "--disable-component-update",
  "--disable-sync",
  "--disable-default-apps",
  "--disable-extensions",
  "--enable-unsafe-swiftshader",
  "--use-angle=swiftshader",
];

// Sanitizer builds run several times slower: their CTest sets MGSO_TEST_TIME_SCALE, which
// stretches every time limit of these tests.
export const TIME_SCALE = Math.max(1, Number(process.env.MGSO_TEST_TIME_SCALE) || 1);
export const scaled = (ms) => ms * TIME_SCALE;

const t0 = Date.now();
export const elapsed = () => ((Date.now() - t0) / 1000).toFixed(1);
export function log(...args) {
  console.log(`[${elapsed()} s]`, ...args);
}

export class TestFailure extends Error {}
export function check(condition, message) {
  if (!condition) throw new TestFailure(message);
}

export function parseArgs(argv, name) {
  const options = {};
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    if (a === "--mgso" || a === "--work") options[a.slice(2)] = path.resolve(argv[++i] ?? "");
    else if (a === "--verbose") options.verbose = true;
    else {
      console.error(`${name}: unknown argument ${a}`);
      process.exit(2);
    }
  }
  if (!options.mgso || !options.work) {
    console.error(`usage: node ${name} --mgso /path/to/mgso --work SCRATCH_DIR [--verbose]`);
    process.exit(2);
  }
  return options;
}

// ---- processes ------------------------------------------------------------------------

const children = new Set();
let browser = null;

// Starts a process; its stdout and stderr are kept (and passed to onLine line by line).
export function start(command, args, { onLine, quiet = false } = {}) {
  const child = spawn(command, args, { stdio: ["ignore", "pipe", "pipe"] });
  const record = { child, output: [], exited: null, command: [command, ...args].join(" ") };
  record.done = new Promise((resolve) => {
    child.on("exit", (code, signal) => {
      record.exited = { code, signal, at: Date.now() };
      children.delete(record);
      resolve(record.exited);
    });
    child.on("error", (error) => {
      record.exited = { code: null, signal: null, error, at: Date.now() };
      children.delete(record);
      resolve(record.exited);
    });
  });
  for (const [stream, name] of [[child.stdout, "out"], [child.stderr, "err"]]) {
    let pending = "";
    stream.setEncoding("utf8");
    stream.on("data", (chunk) => {
      pending += chunk;
      let nl;
      while ((nl = pending.indexOf("\n")) >= 0) {
        const line = pending.slice(0, nl);
        pending = pending.slice(nl + 1);
        record.output.push(`${name}: ${line}`);
        if (!quiet && process.env.MGSO_TEST_VERBOSE) log(`  ${path.basename(command)} ${name}: ${line}`);
        onLine?.(line, name);
      }
    });
  }
  children.add(record);
  return record;
}

export function tail(record, n = 15) {
  return record.output.slice(-n).map((l) => `    ${l}`).join("\n");
}

// Runs a process to its end; fails with its output unless it exits 0 within timeoutMs.
export async function runToEnd(command, args, timeoutMs) {
  const started = Date.now();
  const record = start(command, args);
  timeoutMs = scaled(timeoutMs);
  const timer = setTimeout(() => record.child.kill("SIGKILL"), timeoutMs);
  const exit = await record.done;
  clearTimeout(timer);
  const seconds = ((Date.now() - started) / 1000).toFixed(1);
  check(!exit.error, `cannot start ${command}: ${exit.error?.message}`);
  check(exit.code === 0, `${record.command} failed (exit ${JSON.stringify({ code: exit.code, signal: exit.signal })} after ${seconds} s):\n${tail(record)}`);
  return { record, seconds };
}

// Waits for the `viewer: http://127.0.0.1:PORT/` line of a server process.
export function waitForViewerUrl(record, timeoutMs) {
  timeoutMs = scaled(timeoutMs);
  return new Promise((resolve, reject) => {
    const find = () => {
      for (const line of record.output) {
        const m = /viewer: (http:\/\/127\.0\.0\.1:(\d+)\/)/.exec(line);
        if (m && line.startsWith("out: ")) return { url: m[1], port: Number(m[2]) };
      }
      return null;
    };
    const timer = setInterval(() => {
      const found = find();
      if (found) {
        clearInterval(timer);
        resolve(found);
      } else if (record.exited) {
        clearInterval(timer);
        reject(new TestFailure(`${record.command} exited (${JSON.stringify(record.exited)}) before printing "viewer: http://127.0.0.1:PORT/":\n${tail(record)}`));
      }
    }, 20);
    setTimeout(() => {
      clearInterval(timer);
      reject(new TestFailure(`no "viewer: http://127.0.0.1:PORT/" line from ${record.command} within ${timeoutMs / 1000} s:\n${tail(record)}`));
    }, timeoutMs);
  });
}

export async function cleanup() {
  if (browser) {
    const b = browser;
    browser = null;
    const proc = b.process();
    await Promise.race([b.close().catch(() => {}), new Promise((r) => setTimeout(r, 3000))]);
    if (proc && proc.exitCode === null) proc.kill("SIGKILL");
  }
  for (const record of [...children]) {
    record.child.kill("SIGKILL");
  }
  await Promise.all([...children].map((r) => Promise.race([r.done, new Promise((x) => setTimeout(x, 2000))])));
}

// Runs the test body; prints the outcome, always cleans up, exits 0 on success.
export async function main(name, body, { timeoutMs = 85000 } = {}) {
  timeoutMs = scaled(timeoutMs);
  const onSignal = async () => {
    await cleanup();
    process.exit(1);
  };
  process.on("SIGINT", onSignal);
  process.on("SIGTERM", onSignal);
  const watchdog = setTimeout(async () => {
    console.error(`${name}: FAIL: the test did not finish within ${timeoutMs / 1000} s`);
    await cleanup();
    process.exit(1);
  }, timeoutMs);
  let code = 0;
  try {
    await body();
    log(`${name}: PASS (${elapsed()} s)`);
  } catch (error) {
    code = 1;
    const text = error instanceof TestFailure ? error.message : error.stack ?? String(error);
    console.error(`${name}: FAIL: ${text}`);
  } finally {
    clearTimeout(watchdog);
    await cleanup();
  }
  process.exit(code);
}

// ---- browser --------------------------------------------------------------------------

export async function launchBrowser() {
  const puppeteer = loadPuppeteer();
  browser = await puppeteer.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: CHROMIUM_ARGS,
    defaultViewport: { width: 1280, height: 800, deviceScaleFactor: 1 },
    protocolTimeout: 60000,
  });
  return browser;
}

// A page that may talk to `origin` only (plus data: and blob: URLs, which never leave the
// browser: Spark's workers); every other request is aborted and recorded. Console errors
// and page errors are recorded too.
export async function openPage(origin, { verbose = false } = {}) {
  const page = await browser.newPage();
  const problems = { blocked: [], consoleErrors: [], pageErrors: [], requests: 0 };
  await page.setRequestInterception(true);
  page.on("request", (request) => {
    const url = request.url();
    if (url.startsWith("data:") || url.startsWith("blob:")) return request.continue();
    if (url === origin || url.startsWith(`${origin}/`)) {
      problems.requests += 1;
      return request.continue();
    }
    problems.blocked.push(url);
    return request.abort("blockedbyclient");
  });
  page.on("console", (message) => {
    const type = message.type();
    const text = message.text();
    if (type === "error") {
      const where = message.location()?.url;
      problems.consoleErrors.push(`${text}${where ? ` (${where})` : ""}`);
    }
    if (verbose || process.env.MGSO_TEST_VERBOSE) {
      if (!/GPU stall due to ReadPixels/.test(text)) log(`  page console.${type}: ${text}`);
    }
  });
  page.on("pageerror", (error) => problems.pageErrors.push(error.message ?? String(error)));
  return { page, problems };
}

export function checkPageClean(problems, when) {
  const lines = [];
  if (problems.blocked.length) lines.push(`requests to other origins (aborted): ${problems.blocked.slice(0, 5).join(", ")}`);
  if (problems.consoleErrors.length) lines.push(`console errors: ${problems.consoleErrors.slice(0, 8).join(" | ")}`);
  if (problems.pageErrors.length) lines.push(`page errors: ${problems.pageErrors.slice(0, 8).join(" | ")}`);
  check(lines.length === 0, `${when}: ${lines.join("; ")}`);
}

// ---- HTTP -----------------------------------------------------------------------------

// A GET with `rawPath` sent exactly as written (no normalization of .., %2e, //).
export function rawGet(port, rawPath, timeoutMs = 5000) {
  return new Promise((resolve, reject) => {
    const req = http.request({ host: "127.0.0.1", port, method: "GET", path: rawPath, agent: false }, (res) => {
      const chunks = [];
      res.on("data", (c) => chunks.push(c));
      res.on("end", () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks) }));
      res.on("error", reject);
    });
    req.setTimeout(timeoutMs, () => req.destroy(new Error(`GET ${rawPath}: no answer within ${timeoutMs} ms`)));
    req.on("error", reject);
    req.end();
  });
}

export const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
