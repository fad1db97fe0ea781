// Manual cross-check of an omnindt ULog file with an independent reader, Foxglove's
// @foxglove/ulog (npm), which Foxglove Studio uses. Not part of CTest (needs the npm package):
//   mkdir -p /tmp/fox && cd /tmp/fox && npm init -y && npm install @foxglove/ulog@2.3.2
//   cp <repo>/Tools/ulog/check_foxglove.mjs /tmp/fox/ && node /tmp/fox/check_foxglove.mjs <file.ulg>
// Prints the header, info, parameters, subscriptions and every data-section message decoded.
// Known reader quirks: it needs a timestamp in nested formats (omnindt messages all have one),
// and it lets 'Q' default values overwrite 'P' values in its parameter map.
import { ULog } from "@foxglove/ulog";
import { FileReader } from "@foxglove/ulog/dist/node/index.js";

const big = (k, v) => (typeof v === "bigint" ? v.toString() : v instanceof Uint8Array ? Array.from(v) : v);
const u = new ULog(new FileReader(process.argv[2]));
await u.open();
const h = u.header;
console.log("version", h.version, "start", h.timestamp.toString(), "flags", JSON.stringify(h.flagBits ?? null, big));
console.log("formats", [...h.definitions.keys()].join(","));
console.log("info", JSON.stringify(Object.fromEntries(h.information), big));
console.log("params", JSON.stringify(Object.fromEntries([...h.parameters].map(([k, v]) => [k, v.value])), big));
console.log("subscriptions", [...u.subscriptions].map(([id, s]) => `${id}:${s.name}/${s.multiId}`).join(" "));
console.log("messages", u.messageCount(), "time range", JSON.stringify(u.timeRange(), big));
for await (const m of u.readMessages()) console.log(JSON.stringify(m.value ?? m, big));
