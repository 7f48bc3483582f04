// Reads a trim-mcap file with Foxglove's TypeScript reader (@mcap/core's indexed reader,
// which checks CRCs), decodes every JSON message and prints per-topic counts as JSON.
import { open } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";

const handle = await open(process.argv[2], "r");
try {
  const reader = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(handle),
    decompressHandlers: await loadDecompressHandlers(),
  });
  const counts = {};
  const decoder = new TextDecoder();
  let last = -1n;
  for await (const msg of reader.readMessages()) {
    const topic = reader.channelsById.get(msg.channelId).topic;
    JSON.parse(decoder.decode(msg.data));
    if (msg.logTime < last) throw new Error(`log_time out of order on ${topic}`);
    last = msg.logTime;
    counts[topic] = (counts[topic] ?? 0) + 1;
  }
  process.stdout.write(JSON.stringify({ counts }));
} finally {
  await handle.close();
}
