// Builds MGSO's viewer page: `node build.mjs OUTDIR`.
//
// Bundles src/main.js (ESM, minified, three.js and Spark included) into OUTDIR/viewer.js and
// copies the static files (index.html, viewer.css) beside it. The page loads
// nothing from outside the server that serves it: no CDN, no web fonts.
import * as esbuild from "esbuild";
import { copyFile, mkdir, rm } from "node:fs/promises";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const STATIC_FILES = ["index.html", "viewer.css"];

// Builds into `outDir`; returns the list of files written.
export async function build(outDir, { minify = true, sourcemap = false } = {}) {
  await mkdir(outDir, { recursive: true });
  await rm(path.join(outDir, "viewer.js.map"), { force: true });
  await esbuild.build({
    entryPoints: [path.join(here, "src", "main.js")],
    outfile: path.join(outDir, "viewer.js"),
    bundle: true,
    format: "esm",
    platform: "browser",
    target: ["es2022"],
    minify,
    sourcemap,
    legalComments: "eof",
    logLevel: "warning",
    absWorkingDir: here,
  });
  for (const name of STATIC_FILES) {
    await copyFile(path.join(here, name), path.join(outDir, name));
  }
  return ["viewer.js", ...STATIC_FILES].map((name) => path.join(outDir, name));
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const outDir = process.argv[2];
  if (!outDir || process.argv.length > 3) {
    console.error("usage: node build.mjs OUTDIR");
    process.exit(2);
  }
  try {
    const files = await build(path.resolve(outDir));
    console.log(`viewer: wrote ${files.length} files to ${path.resolve(outDir)}`);
  } catch (error) {
    console.error(`viewer build failed: ${error.message}`);
    process.exit(1);
  }
}
