// Binary little-endian PLY reader for what gsd writes (and any PLY of the same shape): a
// vertex element with float x y z (normals optional), a face element with a list of indices.
// Header-driven, so extra properties and other integer types are read, not assumed.

const SIZES = {
  char: 1, int8: 1, uchar: 1, uint8: 1, short: 2, int16: 2, ushort: 2, uint16: 2,
  int: 4, int32: 4, uint: 4, uint32: 4, float: 4, float32: 4, double: 8, float64: 8,
};

function reader(view, type) {
  switch (type) {
    case 'char': case 'int8': return (o) => view.getInt8(o);
    case 'uchar': case 'uint8': return (o) => view.getUint8(o);
    case 'short': case 'int16': return (o) => view.getInt16(o, true);
    case 'ushort': case 'uint16': return (o) => view.getUint16(o, true);
    case 'int': case 'int32': return (o) => view.getInt32(o, true);
    case 'uint': case 'uint32': return (o) => view.getUint32(o, true);
    case 'float': case 'float32': return (o) => view.getFloat32(o, true);
    case 'double': case 'float64': return (o) => view.getFloat64(o, true);
    default: throw new Error(`PLY: unknown type '${type}'`);
  }
}

function parseHeader(bytes) {
  // The header is ASCII and ends with "end_header\n"; search the first 64 KiB for it.
  const limit = Math.min(bytes.length, 65536);
  const text = new TextDecoder('latin1').decode(bytes.subarray(0, limit));
  const end = text.indexOf('end_header');
  if (!text.startsWith('ply') || end < 0) throw new Error('PLY: no header');
  let bodyStart = end + 'end_header'.length;
  if (text[bodyStart] === '\r') bodyStart += 1;
  bodyStart += 1;  // the newline
  const elements = [];
  let format = '';
  for (const line of text.slice(0, end).split(/\r?\n/)) {
    const w = line.trim().split(/\s+/);
    if (w[0] === 'format') format = w[1];
    else if (w[0] === 'element') elements.push({ name: w[1], count: Number(w[2]), props: [] });
    else if (w[0] === 'property' && elements.length) {
      const el = elements[elements.length - 1];
      if (w[1] === 'list') el.props.push({ name: w[4], list: true, countType: w[2], type: w[3] });
      else el.props.push({ name: w[2], list: false, type: w[1] });
    }
  }
  if (format !== 'binary_little_endian') throw new Error(`PLY: format '${format}' not supported`);
  return { elements, bodyStart };
}

// Returns {positions: Float32Array(3n), normals: Float32Array(3n)|null, indices: Uint32Array}.
export function parsePly(buffer) {
  const bytes = new Uint8Array(buffer);
  const view = new DataView(buffer);
  const { elements, bodyStart } = parseHeader(bytes);
  let offset = bodyStart;
  let positions = new Float32Array(0);
  let normals = null;
  const tris = [];
  for (const el of elements) {
    if (el.name === 'vertex') {
      const fixed = el.props.every((p) => !p.list);
      if (!fixed) throw new Error('PLY: list property on vertices');
      const layout = [];
      let stride = 0;
      for (const p of el.props) {
        layout.push({ name: p.name, at: stride, read: reader(view, p.type) });
        stride += SIZES[p.type];
      }
      const find = (n) => layout.find((l) => l.name === n);
      const [x, y, z] = ['x', 'y', 'z'].map(find);
      if (!x || !y || !z) throw new Error('PLY: vertices without x y z');
      const [nx, ny, nz] = ['nx', 'ny', 'nz'].map(find);
      if (offset + stride * el.count > bytes.length) throw new Error('PLY: truncated vertices');
      positions = new Float32Array(el.count * 3);
      if (nx && ny && nz) normals = new Float32Array(el.count * 3);
      for (let i = 0; i < el.count; i++, offset += stride) {
        positions[3 * i] = x.read(offset + x.at);
        positions[3 * i + 1] = y.read(offset + y.at);
        positions[3 * i + 2] = z.read(offset + z.at);
        if (normals) {
          normals[3 * i] = nx.read(offset + nx.at);
          normals[3 * i + 1] = ny.read(offset + ny.at);
          normals[3 * i + 2] = nz.read(offset + nz.at);
        }
      }
    } else if (el.name === 'face') {
      const list = el.props.find((p) => p.list);
      if (!list || el.props.length !== 1) throw new Error('PLY: faces must hold one index list');
      const readCount = reader(view, list.countType);
      const readIndex = reader(view, list.type);
      const cs = SIZES[list.countType];
      const is = SIZES[list.type];
      for (let f = 0; f < el.count; f++) {
        if (offset + cs > bytes.length) throw new Error('PLY: truncated faces');
        const n = readCount(offset);
        offset += cs;
        if (offset + n * is > bytes.length) throw new Error('PLY: truncated faces');
        const first = readIndex(offset);
        // A polygon becomes a fan of triangles.
        for (let k = 1; k + 1 < n; k++) {
          tris.push(first, readIndex(offset + k * is), readIndex(offset + (k + 1) * is));
        }
        offset += n * is;
      }
    } else {
      throw new Error(`PLY: unexpected element '${el.name}'`);
    }
  }
  const indices = Uint32Array.from(tris);
  const nv = positions.length / 3;
  for (let i = 0; i < indices.length; i++) {
    if (indices[i] >= nv) throw new Error('PLY: face index out of range');
  }
  return { positions, normals, indices };
}
