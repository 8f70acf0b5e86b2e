// gltf-lod command-line front end: parses arguments and calls the library. No logic lives here.
#include "gltflod.h"

#include <clocale>
#include <cstdio>
#include <cstring>

static void printHelp() {
    printf(
        "gltf-lod %s - glTF level-of-detail generator (SESIMP half-edge collapse)\n"
        "\n"
        "Usage: gltf-lod [options] INPUT\n"
        "\n"
        "Options:\n"
        "  --help       show this help and exit\n"
        "  --version    print the version and exit\n"
        "\n"
        "The glTF pipeline (--levels, -o, ...) is not implemented yet.\n"
        "Exit codes: 0 ok, 1 usage, 2 bad input, 3 unsupported input, 4 cannot write output.\n",
        gltflod::kVersion);
}

int main(int argc, char** argv) {
    setlocale(LC_ALL, "C");
    if (argc < 2) {
        fprintf(stderr, "Error: no input file (see gltf-lod --help)\n");
        return 1;
    }
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            printHelp();
            return 0;
        }
        if (!strcmp(argv[i], "--version")) {
            printf("gltf-lod %s\n", gltflod::kVersion);
            return 0;
        }
    }
    for (int i = 1; i < argc; ++i) {
        if (argv[i][0] == '-') {
            fprintf(stderr, "Error: unknown option %s (see gltf-lod --help)\n", argv[i]);
            return 1;
        }
    }
    fprintf(stderr, "Error: %s: the glTF pipeline is not implemented yet\n", argv[1]);
    return 3;
}
