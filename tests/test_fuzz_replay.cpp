// Every input the fuzzer (fuzz/fuzz_pipeline.cpp) ever found a defect with is kept in
// tests/data/fuzz/ and replayed here, in process (so the ASan pass of .ci/run checks them too),
// with the options the fuzz target gave it: each must end in a gltflod::Error or a valid run,
// never a crash, a sanitizer report or another exception.
#include "fuzz_options.h"
#include "gltflod.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace fs = std::filesystem;

TEST_CASE("fuzz: every kept finding replays without a crash") {
    fs::path dir = fs::path(GLTFLOD_TESTS_DIR) / "data" / "fuzz";
    std::vector<fs::path> inputs;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename() != "README.md") inputs.push_back(e.path());
    std::sort(inputs.begin(), inputs.end());
    if (inputs.empty()) {
        MESSAGE("tests/data/fuzz/ holds no finding yet");
        return;
    }
    std::string tmpl = (fs::temp_directory_path() / "gltflod_fuzz_XXXXXX").string();
    REQUIRE(mkdtemp(tmpl.data()) != nullptr);
    for (const fs::path& p : inputs) {
        std::ifstream f(p, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        const uint8_t* data = reinterpret_cast<const uint8_t*>(bytes.data());
        bool glb = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
        std::string input = tmpl + (glb ? "/in.glb" : "/in.gltf");
        std::ofstream(input, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
        gltflod::LodOptions o = gltflod_fuzz::options(data, bytes.size(), input, tmpl);
        INFO(p.filename().string());
        std::string what;
        try {
            gltflod::process(o);
        } catch (const gltflod::Error&) {
        } catch (const std::exception& e) {
            what = e.what();
        }
        CHECK_MESSAGE(what.empty(), "not a gltflod::Error: " << what);
    }
    std::error_code ec;
    fs::remove_all(tmpl, ec);
}
