// Does the live viewer slow the run? Interleaved real-time runs of one sequence: without
// `--view` ("plain"), with `--view` and nobody watching ("server"), and with `--view` and a
// headless Chromium page open on it the whole time ("page": Chromium renders in software
// on the same cores); and a table of what a user would see differ: dropped frames,
// tracking latency, mapping iterations during the stream, ATE, PSNR. docs/viewer.md.
//   node scripts/viewer_bench.mjs --mgso build/bin/mgso --sequence SEQ --out DIR [--runs 3]
//        [--modes plain,server,page]
// (For the busy-core check start `taskset -c 0 sh -c 'while :; do :; done' &` first.)
import fs from "node:fs";
import path from "node:path";
import { cleanup, launchBrowser, openPage, runToEnd, start, waitForViewerUrl } from "../tests/viewer/lib.mjs";

const args = { runs: "3", modes: "plain,server,page" };
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].slice(2)] = process.argv[i + 1];
if (!args.mgso || !args.sequence || !args.out) {
  console.error("usage: node scripts/viewer_bench.mjs --mgso BIN --sequence SEQ --out DIR [--runs N]");
  process.exit(2);
}
fs.mkdirSync(args.out, { recursive: true });

function summary(dir) {
  const m = JSON.parse(fs.readFileSync(path.join(dir, "metrics.json"), "utf8"));
  return {
    dropped: m.dropped_frames,
    p50: m.tracking_latency_ms.p50,
    p95: m.tracking_latency_ms.p95,
    stream_iterations: m.mapping_iterations - m.final_iterations,
    ate: m.ate_percent_of_path,
    psnr: m.psnr_db,
  };
}

async function runWithout(dir) {
  await runToEnd(args.mgso, ["run", args.sequence, "--output", dir, "--realtime"], 600000);  // throws on failure
}

async function runWith(dir, withPage) {
  const run = start(args.mgso, ["run", args.sequence, "--output", dir, "--realtime", "--view", "--port", "0"]);
  const { url } = await waitForViewerUrl(run, 120000);
  let page = null;
  if (withPage) {
    ({ page } = await openPage(url.replace(/\/$/, "")));
    await page.setViewport({ width: 1280, height: 800, deviceScaleFactor: 1 });
    await page.goto(url);
  }
  const exit = await run.done;
  if (page) await page.close().catch(() => {});
  if (exit.code !== 0) throw new Error(`run with --view failed: ${JSON.stringify(exit)}`);
}

const rows = [];
try {
  await launchBrowser();
  for (let i = 0; i < Number(args.runs); ++i) {
    for (const mode of args.modes.split(",")) {
      const dir = path.join(args.out, `${mode}_${i}`);
      fs.rmSync(dir, { recursive: true, force: true });
      await (mode === "plain" ? runWithout(dir) : runWith(dir, mode === "page"));
      rows.push({ run: i, mode, ...summary(dir) });
      console.log(JSON.stringify(rows.at(-1)));
    }
  }
} finally {
  await cleanup();
}
const f = (x, d) => (x == null ? "-" : Number(x).toFixed(d));
console.log("\n| run | mode | dropped | latency p50 / p95 ms | mapping iterations in the stream | ATE % | PSNR dB |");
console.log("|---|---|---|---|---|---|---|");
for (const r of rows) {
  console.log(`| ${r.run} | ${r.mode} | ${r.dropped} | ${f(r.p50, 1)} / ${f(r.p95, 1)} | ${r.stream_iterations} | ${f(r.ate, 3)} | ${f(r.psnr, 2)} |`);
}
