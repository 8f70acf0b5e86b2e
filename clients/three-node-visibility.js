// SPDX-License-Identifier: MIT
// three.js: KHR_node_visibility for GLTFLoader, which (as of 0.187) does not read the extension.
// gltf-lod's `--emit nodes` writes each mesh's levels as sibling nodes <name>_LOD0 ... <name>_LODn
// and hides LOD1..n with {"visible": false}; without this plugin three.js draws every level at once.
//
//   loader.register((parser) => new GLTFNodeVisibilityExtension(parser));
//   const gltf = await loader.loadAsync(url);  // LOD1..n come in with visible = false
//
// A hidden node's object gets visible = false, which hides its subtree too, as the extension
// says. Visibility animated through KHR_animation_pointer is not handled.
export class GLTFNodeVisibilityExtension {
  constructor(parser) {
    this.parser = parser;
    this.name = 'KHR_node_visibility';
  }

  async afterRoot(result) {
    const hidden = new Set();
    (this.parser.json.nodes || []).forEach((node, i) => {
      const ext = node.extensions && node.extensions.KHR_node_visibility;
      if (ext && ext.visible === false) hidden.add(i);
    });
    if (!hidden.size) return;
    for (const i of hidden) (await this.parser.getDependency('node', i)).visible = false;
    // A node shown in several scenes is cloned into the later ones; the loader maps the clones
    // to the node too.
    for (const scene of result.scenes || []) {
      scene.traverse((o) => {
        const a = this.parser.associations.get(o);
        if (a && hidden.has(a.nodes)) o.visible = false;
      });
    }
  }
}
