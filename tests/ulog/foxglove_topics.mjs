// Prints what @foxglove/ulog reads from a .ulg file, one line per subscription
// ("msg_id name multi_id count"), then "logs N" and "messages N", so that a
// test can compare recoil's reader with it line by line.
//   node tests/ulog/foxglove_topics.mjs FILE.ulg
import { createRequire } from "node:module";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, "../../tools/ulog/package.json"));
const { ULog } = require("@foxglove/ulog");
const { FileReader } = require("@foxglove/ulog/node");

const file = process.argv[2];
const ulog = new ULog(new FileReader(file));
await ulog.open();
const counts = ulog.dataMessageCounts();
const ids = [...ulog.subscriptions.keys()].sort((a, b) => a - b);
for (const id of ids) {
  const s = ulog.subscriptions.get(id);
  console.log(`${id} ${s.name} ${s.multiId} ${counts.get(id) ?? 0}`);
}
console.log(`logs ${ulog.logCount()}`);
