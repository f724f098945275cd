// The viewer of a finished run in headless Chromium, against `mgso view`:
//
//   node tests/viewer/browser_test.mjs --mgso /path/to/mgso --work SCRATCH_DIR
//
// Synthesizes a small sequence, runs MGSO on it, serves the run with `mgso view RUN --port
// 0` and checks: the page loads with no console or page errors and no request leaving the
// server; window.mgsoViewer.ready within 60 s; the canvas at an estimated pose
// (mgsoViewer.setView) shows what the rasterizer renders there (/api/frames/k/render.png:
// non-background fraction within 0.1, mean colour within 0.08 per channel) while a view
// turned 180° does not; the drawn trajectory is trajectory.txt's; path traversal and
// hidden or symlinked files answer 403/404 without leaking; SIGINT stops the server with
// exit 0 (or 130) (a hang check: 30 s, not a timing; it takes about 1 s).
import fs from "node:fs";
import path from "node:path";
import * as L from "./lib.mjs";
import { agree, decodeImages, describe, imageStatistics, pixelDifference } from "./compare.mjs";

const NAME = "browser_test";
const argv = process.argv.slice(2);
const options = L.parseArgs(argv, `${NAME}.mjs`);

function readTrajectoryFile(file) {
  const out = [];
  for (const raw of fs.readFileSync(file, "utf8").split("\n")) {
    const line = raw.trim();
    if (!line || line.startsWith("#")) continue;
    const v = line.split(/\s+/).map(Number);
    L.check(v.length === 8 && v.every(Number.isFinite), `${file}: a line that is not "t tx ty tz qx qy qz qw": ${line}`);
    out.push([v[1], v[2], v[3]]);
  }
  return out;
}

function startServer(runDir) {
  return L.start(options.mgso, ["view", runDir, "--port", "0"]);
}

async function checkPaths(port, runDir) {
  // A symlink out of the run folder, to a file and to a folder.
  fs.symlinkSync("/etc/passwd", path.join(runDir, "passwd_link.txt"));
  fs.symlinkSync("/etc", path.join(runDir, "etc_link"));
  const forbidden = [
    "/run/../config.yaml",
    "/run/..%2fconfig.yaml",
    "/run/..%2f..%2fetc/passwd",
    "/run/..%2F..%2F..%2F..%2Fetc%2Fpasswd",
    "/run/%2e%2e/%2e%2e/etc/passwd",
    "/run/%2E%2E%2F%2E%2E%2Fetc%2Fpasswd",
    "/run/report/../../config.yaml",
    "/run/..\\..\\etc\\passwd",
    "/run//etc/passwd",
    "/run/%2fetc%2fpasswd",
    "/run/%2Fetc/passwd",
    "/run/.mgso.lock",
    "/run/%2emgso.lock",
    "/run/passwd_link.txt",
    "/run/etc_link/passwd",
    "/run/renders",
    "/run/metrics.json%00.png",
    "/assets/../../../etc/passwd",
    "/assets/..%2f..%2f..%2f..%2fetc%2fpasswd",
    "/assets/%2e%2e/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
    "/assets//etc/passwd",
    "/api/frames/99999/render.png",
    "/api/frames/-1/render.png",
  ];
  // Paths outside /run and /assets: anything but a leak is fine (a server may answer
  // them with the page).
  const noLeak = ["/../../../../etc/passwd", "/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "//etc/passwd", "/etc/passwd"];
  const failures = [];
  for (const p of forbidden) {
    let answer;
    try {
      answer = await L.rawGet(port, p);
    } catch (error) {
      failures.push(`GET ${p}: ${error.message}`);
      continue;
    }
    const leaked = answer.body.includes("root:");
    if (![403, 404].includes(answer.status) || leaked) {
      failures.push(`GET ${p}: expected 403 or 404 without "root:", got ${answer.status}${leaked ? " WITH /etc/passwd's text" : ""} (${answer.body.length} bytes)`);
    }
  }
  for (const p of noLeak) {
    const answer = await L.rawGet(port, p).catch((error) => ({ status: `error ${error.message}`, body: Buffer.alloc(0) }));
    if (answer.body.includes("root:")) failures.push(`GET ${p}: ${answer.status} WITH /etc/passwd's text`);
  }
  const metrics = await L.rawGet(port, "/run/metrics.json");
  if (metrics.status !== 200) failures.push(`GET /run/metrics.json: expected 200, got ${metrics.status}`);
  else {
    try {
      JSON.parse(metrics.body.toString("utf8"));
    } catch {
      failures.push("GET /run/metrics.json: 200 but not JSON");
    }
  }
  const files = await L.rawGet(port, "/api/files");
  if (files.status !== 200) failures.push(`GET /api/files: expected 200, got ${files.status}`);
  else {
    const list = JSON.parse(files.body.toString("utf8")).files ?? [];
    const bad = list.filter((f) => f.startsWith(".") || f.includes("/.") || f === "passwd_link.txt" || f.startsWith("etc_link"));
    if (bad.length) failures.push(`GET /api/files lists hidden or symlinked entries: ${bad.join(", ")}`);
    if (!list.includes("metrics.json")) failures.push("GET /api/files does not list metrics.json");
  }
  L.log(`paths: ${forbidden.length} forbidden requests, ${noLeak.length} outside /run, /run/metrics.json ${metrics.status}`);
  L.check(failures.length === 0, `path checks:\n  ${failures.join("\n  ")}`);
}

L.main(NAME, async () => {
  const seqDir = path.join(options.work, "seq");
  const runDir = path.join(options.work, "run");
  const synth = await L.runToEnd(options.mgso, ["synth", seqDir, "--frames", "45", "--width", "320", "--height", "240", "--threads", "1"], 60000);
  L.log(`mgso synth: ${synth.seconds} s`);
  const run = await L.runToEnd(options.mgso, ["run", seqDir, "--output", runDir, "--final-iterations", "100"], 60000);
  L.log(`mgso run: ${run.seconds} s`);
  const expected = readTrajectoryFile(path.join(runDir, "trajectory.txt"));
  L.check(expected.length >= 3, `trajectory.txt has ${expected.length} poses`);

  const server = startServer(runDir);
  const { url, port } = await L.waitForViewerUrl(server, 20000);
  const origin = url.replace(/\/$/, "");
  L.log(`server: ${url}`);

  await checkPaths(port, runDir);

  await L.launchBrowser();
  const { page, problems } = await L.openPage(origin, { verbose: options.verbose });
  const loadStart = Date.now();
  await page.goto(url, { waitUntil: "domcontentloaded", timeout: L.scaled(30000) });
  try {
    await page.waitForFunction("window.mgsoViewer && window.mgsoViewer.ready === true", { timeout: L.scaled(60000), polling: 100 });
  } catch {
    L.checkPageClean(problems, "while loading");
    throw new L.TestFailure(`window.mgsoViewer.ready not true within 60 s`);
  }
  const readySeconds = (Date.now() - loadStart) / 1000;
  const count = await page.evaluate(() => window.mgsoViewer.gaussianCount());
  L.log(`page ready in ${readySeconds.toFixed(1)} s, ${count} Gaussians, ${problems.requests} requests`);
  L.check(count > 0, `gaussianCount() is ${count} after ready`);

  // The trajectory as drawn is trajectory.txt's.
  const drawn = await page.evaluate(() => window.mgsoViewer.trajectory());
  L.check(drawn.length === expected.length, `trajectory(): ${drawn.length} poses, trajectory.txt has ${expected.length}`);
  const lo = [0, 1, 2].map((d) => Math.min(...expected.map((p) => p[d])));
  const hi = [0, 1, 2].map((d) => Math.max(...expected.map((p) => p[d])));
  const extent = Math.hypot(...hi.map((h, d) => h - lo[d]));
  let worst = 0;
  let worstAt = -1;
  for (let i = 0; i < expected.length; ++i) {
    const e = Math.max(...[0, 1, 2].map((d) => Math.abs(drawn[i][d] - expected[i][d])));
    if (e > worst) [worst, worstAt] = [e, i];
  }
  L.log(`trajectory: ${drawn.length} poses, extent ${extent.toPrecision(4)}, largest difference ${worst.toExponential(2)} (${(worst / extent).toExponential(2)} of the extent)`);
  L.check(worst <= 1e-5 * extent, `trajectory(): pose ${worstAt} differs from trajectory.txt by ${worst} (> 1e-5 of the extent ${extent})`);

  // The canvas at pose k against the rasterizer's render at pose k.
  const k = Math.floor(expected.length / 2);
  const shoot = async (turnDegrees) => {
    const started = Date.now();
    await page.evaluate((kk, turn) => window.mgsoViewer.setView(kk, turn ? { turnDegrees: turn } : undefined), k, turnDegrees);
    const canvas = await page.$("#view-canvas");
    const png = await canvas.screenshot({ type: "png", encoding: "base64" });
    return { png, seconds: (Date.now() - started) / 1000 };
  };
  const matching = await shoot(0);
  const away = await shoot(180);
  const renderUrl = `/api/frames/${k}/render.png`;
  const renderAnswer = await L.rawGet(port, renderUrl);
  L.check(renderAnswer.status === 200, `GET ${renderUrl}: ${renderAnswer.status}`);
  const [canvasImage, awayImage, renderImage] = await decodeImages(page,
    [`data:image/png;base64,${matching.png}`, `data:image/png;base64,${away.png}`, renderUrl]);
  const [canvasStats, awayStats, renderStats] = [canvasImage, awayImage, renderImage].map(imageStatistics);
  fs.writeFileSync(path.join(options.work, `canvas_pose${k}.png`), Buffer.from(matching.png, "base64"));
  fs.writeFileSync(path.join(options.work, `canvas_pose${k}_turned180.png`), Buffer.from(away.png, "base64"));
  fs.writeFileSync(path.join(options.work, `render_pose${k}.png`), renderAnswer.body);
  const same = agree(canvasStats, renderStats);
  const other = agree(awayStats, renderStats);
  const fmt = (r) => `fraction difference ${r.fraction.toFixed(3)}, colour difference [${r.colour.map((c) => c.toFixed(3)).join(", ")}]`;
  L.log(`pose ${k}: render.png     ${describe(renderStats)}`);
  L.log(`pose ${k}: canvas         ${describe(canvasStats)} (setView ${matching.seconds.toFixed(1)} s): ${fmt(same)}`);
  L.log(`pose ${k}: canvas, 180°   ${describe(awayStats)} (setView ${away.seconds.toFixed(1)} s): ${fmt(other)}`);
  const pixels = pixelDifference(canvasImage, renderImage);
  if (pixels) {
    L.log(`pose ${k}: canvas vs render.png per pixel: mean |difference| [${pixels.meanAbs.map((d) => d.toFixed(4)).join(", ")}], PSNR ${pixels.psnr.toFixed(2)} dB (reported, not checked)`);
  }
  L.check(canvasStats.width === renderStats.width && canvasStats.height === renderStats.height,
    `the canvas screenshot is ${canvasStats.width}x${canvasStats.height}, the render ${renderStats.width}x${renderStats.height}`);
  L.check(renderStats.fraction > 0.05, `the render at pose ${k} is nearly empty (${describe(renderStats)})`);
  L.check(same.match, `the canvas at pose ${k} does not match render.png: ${fmt(same)} (tolerances 0.1 and 0.08)`);
  L.check(!other.match, `the canvas turned 180° at pose ${k} matches render.png too (${fmt(other)}): the comparison cannot tell views apart`);

  // The run's dataset is found and read: the input frame at pose k, undistorted as it was
  // tracked, has the render's size and looks like the render of the map trained on it; and
  // the ground truth is there.
  const info = JSON.parse((await L.rawGet(port, "/api/info")).body.toString("utf8"));
  L.check(info.has_input_frames && info.has_ground_truth,
    `/api/info: has_input_frames ${info.has_input_frames}, has_ground_truth ${info.has_ground_truth}`);
  const inputUrl = `/api/frames/${k}/input.png`;
  const inputAnswer = await L.rawGet(port, inputUrl);
  L.check(inputAnswer.status === 200, `GET ${inputUrl}: ${inputAnswer.status}`);
  const [inputImage, firstInputImage] = await decodeImages(page, [inputUrl, "/api/frames/0/input.png"]);
  const inputVsRender = pixelDifference(inputImage, renderImage);
  L.check(inputVsRender !== null, `the input frame is ${inputImage.width}x${inputImage.height}, the render ${renderImage.width}x${renderImage.height}`);
  const firstVsRender = pixelDifference(firstInputImage, renderImage);
  L.log(`pose ${k}: render.png vs input.png ${inputVsRender.psnr.toFixed(2)} dB, vs the first frame's input ${firstVsRender.psnr.toFixed(2)} dB`);
  L.check(inputVsRender.psnr > 18 && inputVsRender.psnr > firstVsRender.psnr + 3,
    `the render at pose ${k} does not look like its input frame more than like the first one (${inputVsRender.psnr.toFixed(2)} against ${firstVsRender.psnr.toFixed(2)} dB)`);

  const connection = await page.evaluate(() => document.getElementById("connection")?.dataset.state);
  L.log(`connection state: ${connection}`);
  L.check(connection === "finished", `the header shows "${connection}", expected "finished" (a finished run's /api/events sends done)`);
  L.checkPageClean(problems, "the page");

  // SIGINT stops the server (the page still open).
  const sigintAt = Date.now();
  server.child.kill("SIGINT");
  const exit = await Promise.race([server.done, L.sleep(L.scaled(30000)).then(() => null)]);
  L.check(exit !== null, `the server did not exit within ${L.scaled(30000) / 1000} s of SIGINT (hung?):\n${L.tail(server)}`);
  const seconds = ((exit.at - sigintAt) / 1000).toFixed(2);
  L.log(`server after SIGINT: exit ${JSON.stringify({ code: exit.code, signal: exit.signal })} in ${seconds} s`);
  L.check(exit.code === 0 || exit.code === 130 || exit.signal === "SIGINT",
    `the server exited with ${JSON.stringify({ code: exit.code, signal: exit.signal })} after SIGINT, expected 0 or 130:\n${L.tail(server)}`);
});
