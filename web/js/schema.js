// Loads the youbot.v1 schema that the server serves at /proto/ and decodes dashboard frames.
//
// protobufjs comes from npm as a classic script (web/node_modules/protobufjs/dist/
// protobuf.min.js, served at /node_modules/...), which defines the global `protobuf`.
// The page parses the same .proto files as the gRPC API, so the two never drift apart.

const PAYLOAD_KINDS = ['scene', 'poses', 'state', 'map', 'mission', 'status', 'event', 'reply', 'map_update', 'history'];

export { PAYLOAD_KINDS };

// Turns a protobufjs 64-bit value (number, or Long when long.js is present) into a number.
export function toNum(v) {
  if (typeof v === 'number') return v;
  if (v == null) return 0;
  if (typeof v.toNumber === 'function') return v.toNumber();
  return Number(v);
}

export class Schema {
  constructor(root) {
    this.root = root;
    this.DashboardFrame = root.lookupType('youbot.v1.DashboardFrame');
    this.LocalizationMode = root.lookupEnum('youbot.v1.LocalizationMode');
    this.MissionKind = root.lookupEnum('youbot.v1.MissionKind');
    this.MissionState = root.lookupEnum('youbot.v1.MissionState');
    this.GeomType = root.lookupEnum('youbot.v1.SceneGeom.Type');
    this.TableKind = root.lookupEnum('youbot.v1.TableKind');
  }

  // Loads dashboard.proto and its imports from `baseUrl` (default: /proto/ of this page).
  static async load(baseUrl) {
    const pb = globalThis.protobuf;
    if (!pb || typeof pb.Root !== 'function') {
      throw new Error('protobufjs is not loaded (expected /node_modules/protobufjs/dist/protobuf.min.js)');
    }
    const base = new URL(baseUrl || 'proto/', document.baseURI).href;
    const root = new pb.Root();
    // Imports are written relative to proto/ ("youbot/v1/common.proto"), so every
    // path resolves against the proto root, not against the importing file.
    root.resolvePath = (origin, target) => {
      if (/^[a-z]+:\/\//i.test(target)) return target;
      return new URL(target.replace(/^\/+/, ''), base).href;
    };
    await root.load('youbot/v1/dashboard.proto', { keepCase: true });
    root.resolveAll();
    return new Schema(root);
  }

  // Decodes one binary WebSocket message. Returns {kind, frame, payload}.
  decode(buffer) {
    const frame = this.DashboardFrame.decode(new Uint8Array(buffer));
    let kind = frame.payload;
    if (!kind) kind = PAYLOAD_KINDS.find((k) => frame[k] != null) || 'unknown';
    return { kind, frame, payload: frame[kind] };
  }

  enumName(enumType, value) {
    const name = enumType.valuesById[value];
    return name === undefined ? String(value) : name;
  }
}
