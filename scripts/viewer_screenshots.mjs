// Screenshots of the viewer for docs/viewer.md: a finished run (`mgso view RUN`) and a live
// run (`mgso run SEQ --realtime --view`) a few seconds in, in headless Chromium.
//   node scripts/viewer_screenshots.mjs --mgso build/bin/mgso --run RUN_DIR --sequence SEQ \
//        --out docs/images [--mapper-priority normal]
import fs from "node:fs";
import path from "node:path";
import {
  cleanup, launchBrowser, openPage, sleep, start, waitForViewerUrl,
} from "../tests/viewer/lib.mjs";

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].slice(2)] = process.argv[i + 1];
for (const key of ["mgso", "run", "sequence", "out"]) {
  if (!args[key]) {
    console.error("usage: node scripts/viewer_screenshots.mjs --mgso BIN --run RUN_DIR --sequence SEQ --out DIR");
    process.exit(2);
  }
}
fs.mkdirSync(args.out, { recursive: true });

async function shoot(url, file, { wait }) {
  const { page } = await openPage(url.replace(/\/$/, ""));
  await page.setViewport({ width: 1400, height: 860, deviceScaleFactor: 1 });
  await page.goto(url);
  await wait(page);
  await page.screenshot({ path: file, type: "jpeg", quality: 85 });
  console.log(`wrote ${file}`);
  await page.close();
}

try {
  await launchBrowser();
  // A finished run: wait until everything has loaded and the frame inspector has images.
  const view = start(args.mgso, ["view", args.run, "--port", "0"]);
  const { url: runUrl } = await waitForViewerUrl(view, 20000);
  await shoot(runUrl, path.join(args.out, "viewer_run.jpg"), {
    wait: async (page) => {
      await page.waitForFunction(() => window.mgsoViewer?.ready, { timeout: 120000 });
      await sleep(4000);
    },
  });
  view.child.kill("SIGINT");

  // Live: a few seconds into a real-time run.
  const scratch = fs.mkdtempSync("/tmp/mgso-viewer-shot-");
  const live = start(args.mgso, ["run", args.sequence, "--output", path.join(scratch, "run"), "--realtime",
                                 "--view", "--port", "0", "--final-iterations", "0",
                                 ...(args["mapper-priority"] ? ["--set", `run.mapper_priority=${args["mapper-priority"]}`] : [])]);
  const { url: liveUrl } = await waitForViewerUrl(live, 60000);
  await shoot(liveUrl, path.join(args.out, "viewer_live.jpg"), {
    wait: async (page) => {
      // Two thirds into the stream, once the live frame and its render are shown.
      await page.waitForFunction(() => (window.mgsoViewer?.stats?.()?.frames ?? 0) >= 200, { timeout: 60000 });
      await sleep(1000);
    },
  });
  live.child.kill("SIGINT");
} finally {
  await cleanup();
}
