// Validates glTF 2.0 files with the Khronos glTF-Validator (npm package
// `gltf-validator`). Called by scripts/gltf-validate, which installs the package.
//
//   node gltf-validate.cjs VALIDATOR_DIR [--min N] PATH...
//
// PATHs are .glb/.gltf files or folders searched for them. Prints one line per file
// and the messages of files with errors or warnings; exits 1 when any file has an
// error or a warning, or fewer than N files were found.
"use strict";
const fs = require("fs");
const path = require("path");

const [validatorDir, ...rest] = process.argv.slice(2);
const validator = require(validatorDir);
let min = 1;
const roots = [];
for (let i = 0; i < rest.length; i++) {
  if (rest[i] === "--min") min = Number(rest[++i]);
  else roots.push(rest[i]);
}

function collect(p, out) {
  const st = fs.lstatSync(p);
  if (st.isDirectory()) {
    for (const e of fs.readdirSync(p).sort()) collect(path.join(p, e), out);
  } else if (/\.(glb|gltf)$/i.test(p)) {
    out.push(p);
  }
  return out;
}

const SEVERITY = ["error", "warning", "info", "hint"];

async function main() {
  const files = roots.flatMap((r) => collect(r, []));
  let bad = 0;
  for (const file of files) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {
      uri: path.basename(file),
      maxIssues: 100,
      externalResourceFunction: (uri) =>
        new Promise((resolve, reject) => {
          const p = path.join(path.dirname(file), decodeURIComponent(uri));
          fs.readFile(p, (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
        }),
    });
    const i = report.issues;
    const line = `${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`;
    console.log(line);
    if (i.numErrors > 0 || i.numWarnings > 0) {
      bad++;
      for (const m of i.messages) {
        if (m.severity <= 1) console.log(`  ${SEVERITY[m.severity]} ${m.code} at ${m.pointer || "/"}: ${m.message}`);
      }
    }
  }
  if (files.length < min) {
    console.error(`gltf-validate: ${files.length} glTF files found, expected at least ${min}`);
    process.exit(1);
  }
  if (bad > 0) {
    console.error(`gltf-validate: ${bad} of ${files.length} files have errors or warnings`);
    process.exit(1);
  }
  console.log(`gltf-validate: ${files.length} files, 0 errors, 0 warnings`);
}

main().catch((e) => {
  console.error("gltf-validate:", e);
  process.exit(1);
});
