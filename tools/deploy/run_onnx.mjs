// Runs an exported policy.onnx with a stock ONNX runtime, onnxruntime-web
// (its WebAssembly CPU backend) under node, on a batch of observations.
//   node tools/deploy/run_onnx.mjs MODEL.onnx OBSERVATIONS.f32 ROWS ACTIONS.f32
// OBSERVATIONS.f32: ROWS x observation_size float32 (little-endian, row-major);
// ACTIONS.f32 is written as ROWS x 3 float32. The packages come from
// tools/deploy/package-lock.json (tools/bootstrap.sh runs `npm ci` here).
import { readFileSync, writeFileSync } from 'node:fs';
import * as ort from 'onnxruntime-web';

const [modelPath, observationPath, rowsText, actionPath] = process.argv.slice(2);
if (!actionPath) {
  console.error('usage: node run_onnx.mjs MODEL.onnx OBSERVATIONS.f32 ROWS ACTIONS.f32');
  process.exit(2);
}
ort.env.wasm.numThreads = 1;
const session = await ort.InferenceSession.create(new Uint8Array(readFileSync(modelPath)), {
  executionProviders: ['wasm'],
});
if (session.inputNames.join() !== 'observation' || session.outputNames.join() !== 'action') {
  console.error(`expected input "observation" and output "action", got ${session.inputNames} -> ${session.outputNames}`);
  process.exit(1);
}
const rows = Number(rowsText);
const observations = new Float32Array(new Uint8Array(readFileSync(observationPath)).buffer);
if (!(rows > 0) || observations.length % rows !== 0) {
  console.error(`${observationPath}: ${observations.length} floats do not split into ${rows} rows`);
  process.exit(1);
}
const input = new ort.Tensor('float32', observations, [rows, observations.length / rows]);
const { action } = await session.run({ observation: input });
if (action.type !== 'float32' || action.dims.join() !== `${rows},3`) {
  console.error(`expected float32 [${rows}, 3] actions, got ${action.type} [${action.dims}]`);
  process.exit(1);
}
writeFileSync(actionPath, new Uint8Array(action.data.buffer, action.data.byteOffset, action.data.byteLength));
console.log(`onnxruntime-web ${ort.env.versions?.web ?? ''}: ${rows} rows of ${observations.length / rows} -> 3`);
