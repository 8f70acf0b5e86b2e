// Links gltf-lod::gltflod from the installed package and calls into it.
#include <gltflod.h>

#include <cstdio>

int main() {
    std::printf("gltflod %s: %s\n", gltflod::kVersion, gltflod::defaultOutputPath("scene.glb").c_str());
    return 0;
}
