#!/usr/bin/env node
// scripts/gltf-validate.js — the Khronos glTF validator (npm's `gltf-validator`, a JS library
// without a command line) on one .glb/.gltf file.
//
//   node scripts/gltf-validate.js head.glb            # summary + every error and warning
//   node scripts/gltf-validate.js --json head.glb     # the validator's whole report (JSON)
//
// Exit status: 0 no error and no warning (infos and hints are printed, not counted), 1 any
// error or warning, 2 bad arguments or an unreadable file, 3 the gltf-validator package is not
// installed (`npm install -g gltf-validator`, scripts/setup.sh) — tests skip on 3.
'use strict';
const fs = require('fs');
const path = require('path');
const { execSync } = require('child_process');

function loadValidator() {
  try {
    return require('gltf-validator');
  } catch (e) {
    // A global install is not on require's path unless NODE_PATH says so.
    try {
      const root = execSync('npm root -g', { stdio: ['ignore', 'pipe', 'ignore'] }).toString().trim();
      return require(path.join(root, 'gltf-validator'));
    } catch (e2) {
      return null;
    }
  }
}

const args = process.argv.slice(2);
const json = args.includes('--json');
const files = args.filter((a) => a !== '--json');
if (files.length !== 1) {
  console.error('usage: gltf-validate.js [--json] FILE.glb');
  process.exit(2);
}
const validator = loadValidator();
if (!validator) {
  console.error('gltf-validate: the gltf-validator package is not installed (npm install -g gltf-validator)');
  process.exit(3);
}
let bytes;
try {
  bytes = fs.readFileSync(files[0]);
} catch (e) {
  console.error(`gltf-validate: ${files[0]}: ${e.message}`);
  process.exit(2);
}
validator
  .validateBytes(new Uint8Array(bytes), { uri: path.basename(files[0]), maxIssues: 0 })
  .then((report) => {
    const n = report.issues;
    if (json) {
      console.log(JSON.stringify(report, null, 2));
    } else {
      console.log(`${files[0]}: validator ${report.validatorVersion}: ${n.numErrors} errors, ` +
                  `${n.numWarnings} warnings, ${n.numInfos} infos, ${n.numHints} hints`);
      const sev = ['error', 'warning', 'info', 'hint'];
      for (const m of n.messages)
        console.log(`  ${sev[m.severity] || m.severity}: ${m.code} ${m.pointer || ''}: ${m.message}`);
      const info = report.info || {};
      if (info.generator) console.log(`  generator: ${info.generator}`);
      console.log(`  draw calls ${info.drawCallCount ?? '?'}, materials ${info.materialCount ?? '?'}, ` +
                  `animations ${info.animationCount ?? '?'}, morph targets ${info.hasMorphTargets}, ` +
                  `textures ${info.hasTextures}, vertices ${info.totalVertexCount ?? '?'}, ` +
                  `triangles ${info.totalTriangleCount ?? '?'}`);
    }
    process.exit(n.numErrors > 0 || n.numWarnings > 0 ? 1 : 0);
  })
  .catch((e) => {
    console.error(`gltf-validate: ${files[0]}: ${e}`);
    process.exit(1);
  });
