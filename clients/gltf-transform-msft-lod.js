// SPDX-License-Identifier: MIT
// glTF-Transform: MSFT_lod as an extension, so that a script that registers it keeps gltf-lod's
// chains. Without it glTF-Transform drops MSFT_lod on read ("Missing optional extension") and
// keeps LOD1..n as nodes in no scene that nothing points at, which prune() then removes. With it,
// each LOD0 node holds an Lod property whose levels are references to the level nodes: prune()
// sees them as used, dedup(), draco(), meshopt() and texture steps rewrite the meshes and
// textures under them, and the writer turns the references back into node indices.
// MSFT_screencoverage and lod_errors are node extras, which glTF-Transform keeps as they are.
//
//   import { MSFTLod } from './clients/gltf-transform-msft-lod.js';
//   const io = new NodeIO().registerExtensions([...ALL_EXTENSIONS, MSFTLod]);
//   const doc = await io.read('in.glb');
//   await doc.transform(dedup(), prune());
//   await io.write('out.glb', doc);
//
// A level node removed from a chain (node.dispose()) leaves it; the extras then no longer have
// ids + 1 values, and readers that check (three-gltf-extensions, clients/*-msft-lod.js) ignore them.
import { Extension, ExtensionProperty, PropertyType, RefList } from '@gltf-transform/core';

const NAME = 'MSFT_lod';

export class Lod extends ExtensionProperty {
  static EXTENSION_NAME = NAME;

  init() {
    this.extensionName = NAME;
    this.propertyType = 'Lod';
    this.parentTypes = [PropertyType.NODE];
  }

  getDefaults() {
    return Object.assign(super.getDefaults(), { levels: new RefList() });
  }

  // Levels after LOD0 (the node holding this property), finest first.
  listLevels() { return this.listRefs('levels'); }
  addLevel(node) { return this.addRef('levels', node); }
  removeLevel(node) { return this.removeRef('levels', node); }
}

export class MSFTLod extends Extension {
  static EXTENSION_NAME = NAME;
  extensionName = NAME;

  createLod() { return new Lod(this.document.getGraph()); }

  read(context) {
    const defs = context.jsonDoc.json.nodes || [];
    defs.forEach((def, i) => {
      const ext = def.extensions && def.extensions[NAME];
      if (!ext || !Array.isArray(ext.ids)) return;
      const lod = this.createLod();
      for (const id of ext.ids) if (context.nodes[id]) lod.addLevel(context.nodes[id]);
      context.nodes[i].setExtension(NAME, lod);
    });
    return this;
  }

  write(context) {
    const json = context.jsonDoc.json;
    for (const node of this.document.getRoot().listNodes()) {
      const lod = node.getExtension(NAME);
      if (!lod) continue;
      const ids = lod.listLevels().map((n) => context.nodeIndexMap.get(n)).filter((i) => i !== undefined);
      if (!ids.length) continue;
      const def = json.nodes[context.nodeIndexMap.get(node)];
      def.extensions = def.extensions || {};
      def.extensions[NAME] = { ids };
    }
    return this;
  }
}
