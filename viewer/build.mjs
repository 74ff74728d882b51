// Bundles the viewer (src/) with three.js and uPlot from node_modules into dist/: index.html,
// viewer.js (an IIFE: module scripts do not load from file://), viewer.css, and the licences
// of the bundled packages. `genu view` writes these next to the page's data.js.
import * as esbuild from "esbuild";
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const dist = path.join(here, "dist");
fs.rmSync(dist, { recursive: true, force: true });
fs.mkdirSync(dist);

await esbuild.build({
  entryPoints: [path.join(here, "src/main.js")],
  bundle: true,
  minify: true,
  format: "iife",
  target: ["chrome100", "firefox100", "safari15"],
  outfile: path.join(dist, "viewer.js"),
  legalComments: "none",
  logLevel: "warning",
});
fs.copyFileSync(path.join(here, "src/index.html"), path.join(dist, "index.html"));

// The licences of what the bundle holds, as their packages ship them.
let licences = "";
for (const pkg of ["three", "uplot"]) {
  const dir = path.join(here, "node_modules", pkg);
  const version = JSON.parse(fs.readFileSync(path.join(dir, "package.json"), "utf8")).version;
  const file = fs.readdirSync(dir).find((f) => /^licen[cs]e/i.test(f));
  licences += `${pkg} ${version}\n\n${fs.readFileSync(path.join(dir, file), "utf8")}\n\n`;
}
fs.writeFileSync(path.join(dist, "THIRD_PARTY_LICENSES.txt"), licences);

for (const f of fs.readdirSync(dist).sort()) {
  console.log(`viewer/dist/${f} ${fs.statSync(path.join(dist, f)).size} bytes`);
}
