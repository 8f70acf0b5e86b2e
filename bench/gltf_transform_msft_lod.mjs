// glTF-Transform CLI config (`gltf-transform --config FILE ...`) that teaches it MSFT_lod, which it
// does not know and would otherwise drop on read ("Missing optional extension"), leaving gltf-lod's
// LOD1..n nodes (in no scene) unreachable. The extension is the one gltf-lod ships,
// clients/gltf-transform-msft-lod.js. bench/bench_compress.sh copies both files into
// build/bench-npm/ so that the imports resolve to the glTF-Transform install there.
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { MSFTLod } from './gltf-transform-msft-lod.js';

export default { extensions: [...ALL_EXTENSIONS, MSFTLod] };
