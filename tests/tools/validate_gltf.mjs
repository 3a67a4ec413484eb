// Runs the Khronos glTF Validator (npm package gltf-validator) on each file given and prints what
// it reports. Exits 1 when a file has an error or a warning, 2 when the validator is missing.
//   node validate_gltf.mjs NODE_MODULES_DIR FILE...
import fs from 'fs';
import path from 'path';
import { createRequire } from 'module';

const [modules, ...files] = process.argv.slice(2);
let validator;
try {
  validator = createRequire(path.join(path.resolve(modules), 'noop.js'))('gltf-validator');
} catch (e) {
  console.error(`gltf-validator is not installed in ${modules}: run cmake/test-tools.sh (make test does)`);
  process.exit(2);
}
let bad = false;
for (const f of files) {
  const r = await validator.validateBytes(new Uint8Array(fs.readFileSync(f)), { uri: f, maxIssues: 50 });
  const i = r.issues;
  console.log(`${f}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ` +
              `${i.numHints} hints (gltf-validator ${r.validatorVersion})`);
  for (const m of i.messages) console.log(`  ${m.code} at ${m.pointer}: ${m.message}`);
  if (i.numErrors > 0 || i.numWarnings > 0) bad = true;
}
process.exit(bad ? 1 : 0);
