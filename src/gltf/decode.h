// Internal: decoding of compressed input, called by readDocument (read.cpp).
#pragma once

#include "document.h"

namespace gltflod {

// Decodes every bufferView with EXT_meshopt_compression / KHR_meshopt_compression into a new
// buffer and points the view at it; the extension is removed (views and extension lists).
// Runs before the bufferViews are checked. Throws Error(Input) naming the bufferView.
void decodeMeshoptViews(Document* doc);

// Decodes every primitive with KHR_draco_mesh_compression into ordinary accessors in a new
// buffer; the extension is removed (primitives and extension lists). Throws Error(Input)
// naming the primitive.
void decodeDracoPrimitives(Document* doc);

}  // namespace gltflod
