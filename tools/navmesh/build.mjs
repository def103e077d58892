// Builds a Recast/Detour navmesh for a mesh with Habitat's settings (habitat-sim
// NavMeshSettings::setDefaults) using the real Recast (recast-navigation's WASM build), writes it
// in RecastDemo's "MSET" tile-set format (habitat-sim's version 1 .navmesh), and records Detour's
// straight paths between seeded point pairs as golden values for sasra's reader.
//
//   npm install --prefix tools/navmesh recast-navigation@0.44.0
//   node tools/navmesh/build.mjs <mesh.obj> <out.navmesh> <out.golden.json> [pairs] [seed]
import { readFileSync, writeFileSync } from 'node:fs';
import { init, exportNavMesh, NavMeshQuery } from 'recast-navigation';
import { generateSoloNavMesh } from 'recast-navigation/generators';

const [objPath, navPath, goldenPath, pairsArg, seedArg] = process.argv.slice(2);
if (!goldenPath) {
  console.error('usage: node build.mjs <mesh.obj> <out.navmesh> <out.golden.json> [pairs] [seed]');
  process.exit(2);
}
const pairs = Number(pairsArg ?? 40);
let state = BigInt(seedArg ?? 1) || 1n;

// Habitat's defaults in Recast's units: voxels for heights, radii and lengths.
const cs = 0.05, ch = 0.2;
const config = {
  cs, ch,
  walkableSlopeAngle: 45,
  walkableHeight: Math.ceil(1.5 / ch),
  walkableClimb: Math.floor(0.2 / ch),
  walkableRadius: Math.ceil(0.1 / cs),
  maxEdgeLen: 12 / cs,
  maxSimplificationError: 1.3,
  minRegionArea: 20,
  mergeRegionArea: 20,
  maxVertsPerPoly: 6,
  // Habitat's 6 cells (0.3 m) makes this WASM build read out of bounds in buildPolyMeshDetail;
  // 6 m samples no interior points, so the detail mesh is the polygons themselves: the same
  // surface on flat floors, up to detailSampleMaxError off it on slopes and stairs.
  detailSampleDist: 6,
  detailSampleMaxError: 1 * ch,
};

function readObj(text) {
  const positions = [], indices = [];
  for (const line of text.split('\n')) {
    const f = line.trim().split(/\s+/);
    if (f[0] === 'v') positions.push(+f[1], +f[2], +f[3]);
    if (f[0] === 'f') {
      const idx = f.slice(1).map((s) => parseInt(s.split('/')[0], 10) - 1);
      for (let k = 1; k + 1 < idx.length; k++) indices.push(idx[0], idx[k], idx[k + 1]);
    }
  }
  return { positions, indices };
}

// xorshift64*, so the pairs are the same on every machine.
function random() {
  state ^= state >> 12n; state ^= (state << 25n) & 0xffffffffffffffffn; state ^= state >> 27n;
  const x = (state * 0x2545f4914f6cdd1dn) & 0xffffffffffffffffn;
  return Number(x >> 11n) / 2 ** 53;
}

await init();
const { positions, indices } = readObj(readFileSync(objPath, 'utf8'));
const result = generateSoloNavMesh(positions, indices, config);
if (!result.success) {
  console.error(`navmesh generation failed: ${result.error}`);
  process.exit(1);
}
const navMesh = result.navMesh;
writeFileSync(navPath, exportNavMesh(navMesh));
const query = new NavMeshQuery(navMesh);
let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
for (let i = 0; i < positions.length; i += 3) {
  for (let a = 0; a < 3; a++) {
    lo[a] = Math.min(lo[a], positions[i + a]);
    hi[a] = Math.max(hi[a], positions[i + a]);
  }
}
const point = () => {
  const p = { x: lo[0] + random() * (hi[0] - lo[0]), y: lo[1], z: lo[2] + random() * (hi[2] - lo[2]) };
  const c = query.findClosestPoint(p, { halfExtents: { x: 2, y: 4, z: 2 } });
  return c.success ? c.point : null;
};
const out = [];
while (out.length < pairs) {
  const a = point(), b = point();
  if (!a || !b) continue;
  const path = query.computePath(a, b, { halfExtents: { x: 2, y: 4, z: 2 } });
  if (!path.success) continue;
  const pts = path.path.map((p) => [p.x, p.y, p.z]);
  const last = pts[pts.length - 1];
  // computePath ends at the nearest reachable point when the goal's island differs.
  const reached = Math.hypot(last[0] - b.x, last[2] - b.z) < 1e-3;
  let length = 0;
  for (let k = 1; k < pts.length; k++) {
    length += Math.hypot(pts[k][0] - pts[k - 1][0], pts[k][1] - pts[k - 1][1], pts[k][2] - pts[k - 1][2]);
  }
  out.push({ start: [a.x, a.y, a.z], end: [b.x, b.y, b.z], reached, length, path: pts });
}
writeFileSync(goldenPath, JSON.stringify({ config, mesh: objPath.split('/').pop(), pairs: out }, null, 1));
console.log(`wrote ${navPath} and ${goldenPath} (${out.length} pairs)`);
