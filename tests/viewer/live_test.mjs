// The viewer of a live run in headless Chromium, against `mgso run ... --view`:
//
//   node tests/viewer/live_test.mjs --mgso /path/to/mgso --work SCRATCH_DIR
//
// Synthesizes a 240-frame sequence, runs MGSO on it in real time with the viewer
// (`--realtime --view --port 0 --final-iterations 0`, the mapper at the normal class), opens the page as soon as the
// server prints its address and samples window.mgsoViewer.gaussianCount() and
// stats().frames every 0.5 s until the run exits. Passes when the Gaussian count grew
// (strictly, between samples) at least twice and the frame count grew, with no console or
// page errors and no request leaving the server, and the run exited 0.

import path from "node:path";
import * as L from "./lib.mjs";

const NAME = "live_test";
const argv = process.argv.slice(2);
const options = L.parseArgs(argv, `${NAME}.mjs`);

function startRun(seqDir, runDir) {
  // The mapper at the normal class: at its default (idle) it gets no CPU time while CTest
  // runs another test beside this one, and the map would not grow during the stream (what
  // this test watches on the page, not the mapper's scheduling). Sanitizer builds track
  // several times slower: the stream plays slower by the same factor, so that the mapper
  // still trains (and the map grows) while frames arrive.
  const rate = L.TIME_SCALE > 1 ? ["--fps", String(30 / L.TIME_SCALE)] : [];
  return L.start(options.mgso, ["run", seqDir, "--output", runDir, "--realtime", "--view", "--port", "0",
    "--final-iterations", "0", "--set", "run.mapper_priority=normal", ...rate]);
}

function sample(page) {
  const probe = page.evaluate(() => {
    const v = window.mgsoViewer;
    if (!v) return { ready: false, gaussians: null, frames: null };
    const stats = v.stats();
    return { ready: v.ready, gaussians: v.gaussianCount(), frames: stats ? stats.frames : null, done: !!stats?.done };
  });
  return Promise.race([probe.catch((error) => ({ error: error.message })), L.sleep(4000).then(() => ({ error: "no answer within 4 s" }))]);
}

L.main(NAME, async () => {
  const seqDir = path.join(options.work, "seq");
  const runDir = path.join(options.work, "run");
  const synth = await L.runToEnd(options.mgso, ["synth", seqDir, "--frames", "240", "--width", "320", "--height", "240", "--threads", "1"], 70000);
  L.log(`mgso synth: ${synth.seconds} s`);

  await L.launchBrowser();
  const run = startRun(seqDir, runDir);
  const runStart = Date.now();
  const { url } = await L.waitForViewerUrl(run, 30000);
  const origin = url.replace(/\/$/, "");
  L.log(`viewer line after ${((Date.now() - runStart) / 1000).toFixed(1)} s: ${url}`);
  const { page, problems } = await L.openPage(origin, { verbose: options.verbose });
  const navigation = page.goto(url, { waitUntil: "domcontentloaded", timeout: L.scaled(30000) }).catch((error) => ({ error }));

  const samples = [];
  while (!run.exited) {
    const at = (Date.now() - runStart) / 1000;
    const s = await sample(page);
    samples.push({ at, ...s });
    await Promise.race([run.done, L.sleep(500)]);
  }
  const exit = run.exited;
  const nav = await navigation;
  L.log(`run exited ${JSON.stringify({ code: exit.code, signal: exit.signal })} after ${((exit.at - runStart) / 1000).toFixed(1)} s`);
  await L.sleep(1500);
  const final = await page.evaluate(() => ({
    connection: document.getElementById("connection")?.dataset.state,
    gaussians: window.mgsoViewer?.gaussianCount(),
    stats: window.mgsoViewer?.stats(),
  })).catch((error) => ({ error: error.message }));

  console.log("  t (s)   ready  gaussians  frames");
  for (const s of samples) {
    const row = s.error ? `  ${s.error}` : `  ${String(s.ready).padEnd(5)}  ${String(s.gaussians ?? "-").padStart(9)}  ${String(s.frames ?? "-").padStart(6)}${s.done ? "  done" : ""}`;
    console.log(`  ${s.at.toFixed(1).padStart(5)} ${row}`);
  }
  L.log(`after the run: connection "${final.connection}", ${final.gaussians} Gaussians, stats ${JSON.stringify(final.stats)}`);

  L.check(!(nav && nav.error), `loading the page: ${nav?.error?.message}`);
  L.check(exit.code === 0, `the run exited with ${JSON.stringify({ code: exit.code, signal: exit.signal })}:\n${L.tail(run)}`);
  const valid = samples.filter((s) => !s.error && s.gaussians !== null);
  let growths = 0;
  for (let i = 1; i < valid.length; ++i) if (valid[i].gaussians > valid[i - 1].gaussians) growths += 1;
  const frames = valid.map((s) => s.frames).filter((f) => typeof f === "number");
  const framesGrew = frames.length >= 2 && Math.max(...frames) > frames[0];
  L.log(`${samples.length} samples, ${valid.length} with the viewer up; the Gaussian count grew ${growths} times; frames ${frames.length ? `${frames[0]} -> ${Math.max(...frames)}` : "never reported"}`);
  L.checkPageClean(problems, "the page");
  L.check(growths >= 2, `the Gaussian count grew ${growths} times between samples (at least 2 expected)`);
  L.check(framesGrew, `stats().frames did not grow (${frames.join(", ") || "no stats"})`);
  L.check(["finished", "disconnected"].includes(final.connection),
    `after the run the header shows "${final.connection}", expected "finished" or "disconnected"`);
});
