// glTF-Transform CLI config (`gltf-transform --config FILE ...`) that teaches it MSFT_lod, which it
// does not know and would otherwise drop on read ("Missing optional extension"), leaving gltf-lod's
// LOD1..n nodes (in no scene) unreachable. Each node's MSFT_lod `ids` become references to the LOD
// nodes, written back as indices. Node extras (MSFT_screencoverage) are kept by glTF-Transform anyway.
// bench/bench_compress.sh copies this file into build/bench-npm/ so that the imports below resolve
// to the glTF-Transform install there.
import { Extension, ExtensionProperty, PropertyType, RefList } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';

const NAME = 'MSFT_lod';

class Lod extends ExtensionProperty {
  static EXTENSION_NAME = NAME;
  init() {
    this.extensionName = NAME;
    this.propertyType = 'Lod';
    this.parentTypes = [PropertyType.NODE];
  }
  getDefaults() {
    return Object.assign(super.getDefaults(), { lods: new RefList() });
  }
  addLod(node) { return this.addRef('lods', node); }
  listLods() { return this.listRefs('lods'); }
}

class MSFTLod extends Extension {
  static EXTENSION_NAME = NAME;
  extensionName = NAME;
  createLod() { return new Lod(this.document.getGraph()); }
  read(context) {
    (context.jsonDoc.json.nodes || []).forEach((nodeDef, i) => {
      const def = nodeDef.extensions && nodeDef.extensions[NAME];
      if (!def) return;
      const lod = this.createLod();
      for (const id of def.ids || []) lod.addLod(context.nodes[id]);
      context.nodes[i].setExtension(NAME, lod);
    });
    return this;
  }
  write(context) {
    const json = context.jsonDoc.json;
    for (const node of this.document.getRoot().listNodes()) {
      const lod = node.getExtension(NAME);
      if (!lod) continue;
      const nodeDef = json.nodes[context.nodeIndexMap.get(node)];
      nodeDef.extensions = nodeDef.extensions || {};
      nodeDef.extensions[NAME] = { ids: lod.listLods().map((n) => context.nodeIndexMap.get(n)) };
    }
    return this;
  }
}

export default { extensions: [...ALL_EXTENSIONS, MSFTLod] };
