// Prints the official JSON Schemas of @foxglove/schemas as one JSON object keyed by schema
// name ("foxglove.FrameTransform", ...), for check_python.py --foxglove-schemas.
import { createRequire } from "node:module";
const require = createRequire(import.meta.url);
const schemas = require("@foxglove/schemas/jsonschema.js");
const out = {};
for (const s of Object.values(schemas)) {
  if (s && typeof s === "object" && typeof s.title === "string") out[s.title] = s;
}
process.stdout.write(JSON.stringify(out));
