// Read an MCAP file with the format's reference TypeScript library (@mcap/core's indexed reader,
// decompression from @mcap/support) and print what it holds as JSON: the header, the statistics,
// the channels with their schemas, the chunk indexes, and every message with its data as text.
// CRCs validated: every chunk's and the summary's by the reader, the data section's against
// @foxglove/crc here. Exit 1 with the reader's message if the file is not valid.
// Usage: node mcap_read.mjs FILE.mcap > FILE.json
import { McapIndexedReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { crc32 } from "@foxglove/crc";
import fs from "node:fs/promises";

const path = process.argv[2];
try {
  const bytes = new Uint8Array(await fs.readFile(path));
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers: await loadDecompressHandlers() });
  const dataCrc = reader.dataSectionCrc === undefined ? null : crc32(bytes.subarray(0, Number(reader.dataEndOffset)));
  if (dataCrc !== null && dataCrc !== reader.dataSectionCrc) throw new Error(`data section CRC ${dataCrc} (the file says ${reader.dataSectionCrc})`);
  const decoder = new TextDecoder();
  const messages = [];
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    messages.push({ topic: reader.channelsById.get(m.channelId).topic, sequence: m.sequence, log_time: m.logTime.toString(), publish_time: m.publishTime.toString(), data: decoder.decode(m.data) });
  }
  const stats = reader.statistics;
  const out = {
    header: reader.header,
    data_section_crc_checked: dataCrc !== null,
    statistics: stats && { message_count: Number(stats.messageCount), chunk_count: stats.chunkCount, channel_count: stats.channelCount, schema_count: stats.schemaCount,
      channel_message_counts: Object.fromEntries([...stats.channelMessageCounts].map(([id, n]) => [reader.channelsById.get(id).topic, Number(n)])) },
    channels: [...reader.channelsById.values()].map((c) => {
      const s = reader.schemasById.get(c.schemaId);
      return { topic: c.topic, message_encoding: c.messageEncoding, metadata: Object.fromEntries(c.metadata), schema_name: s?.name, schema_encoding: s?.encoding, schema: s ? decoder.decode(s.data) : null };
    }),
    chunks: reader.chunkIndexes.map((c) => ({ compression: c.compression, compressed: Number(c.compressedSize), uncompressed: Number(c.uncompressedSize) })),
    messages,
  };
  process.stdout.write(JSON.stringify(out));
} catch (e) {
  console.error(`mcap_read.mjs: ${path}: ${e.message}`);
  process.exit(1);
}
