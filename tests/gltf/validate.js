#!/usr/bin/env node
// Runs the Khronos glTF validator (npm package gltf-validator) on .gltf/.glb
// files: prints one summary line per file (errors, warnings, infos, hints and
// the messages of the errors and warnings) and exits 1 when any file has an
// error, 2 on bad usage or an unreadable file.
//
//   node tests/gltf/validate.js FILE...        (NODE_PATH or a require path must find gltf-validator)
//   GLTF_VALIDATOR_DIR=build/npm/node_modules/gltf-validator node tests/gltf/validate.js FILE...
'use strict';
const fs = require('fs');
const path = require('path');

const validator = require(process.env.GLTF_VALIDATOR_DIR || 'gltf-validator');
const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: validate.js FILE.gltf|FILE.glb ...');
  process.exit(2);
}

async function validate(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 100,
    // Everything is embedded; an external reference would be a bug.
    externalResourceFunction: (uri) => Promise.reject(new Error('external resource ' + uri)),
  });
  const i = report.issues;
  console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ` +
              `${i.numHints} hints (validator ${report.validatorVersion})`);
  const severity = ['error', 'warning', 'info', 'hint'];
  for (const m of i.messages)
    console.log(`  ${severity[m.severity] || m.severity} ${m.code} at ${m.pointer || '/'}: ${m.message}`);
  if (report.info)
    console.log(`  info: ${report.info.totalVertexCount} vertices, ${report.info.drawCallCount} draw calls, ` +
                `${report.info.materialCount} materials`);
  return i.numErrors;
}

(async () => {
  let errors = 0;
  for (const f of files) {
    try {
      errors += await validate(f);
    } catch (e) {
      console.error(`${f}: ${e.message || e}`);
      process.exit(2);
    }
  }
  process.exit(errors > 0 ? 1 : 0);
})();
