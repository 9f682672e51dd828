// SPDX-License-Identifier: Apache-2.0
// Writes tests/golden/golden_vectors.hpp: the golden sequence (fixed seeds) and everything the
// reference pipeline, the controller and the sensing loop produce on it, the adaptive sequence and
// the amplitude sequence likewise, as bit patterns.
//
//   batdeck_generate_golden <output file>      (target batdeck_golden_regenerate writes the
//                                                committed file in the source tree)

#include <cstdio>
#include <string>

#include "golden_generator.hpp"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s <output golden_vectors.hpp>\n", argv[0]);
        return 2;
    }
    const batdeck::golden::GoldenSequence seq = batdeck::golden::make_sequence();
    if (!seq.kernels_agree) {
        std::fprintf(stderr, "generate_golden: the kernel and the portable loop disagree\n");
        return 1;
    }
    const std::string text = batdeck::golden::render_header(seq);
    std::FILE* f = std::fopen(argv[1], "wb");
    if (f == nullptr) {
        std::fprintf(stderr, "generate_golden: cannot write %s\n", argv[1]);
        return 1;
    }
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (std::fclose(f) != 0 || !ok) {
        std::fprintf(stderr, "generate_golden: write error on %s\n", argv[1]);
        return 1;
    }
    std::printf("generate_golden: %zu + %zu adaptive + %zu amplitude frames -> %s\n",
                seq.frames.size(), seq.adaptive_frames.size(), seq.amplitude_frames.size(),
                argv[1]);
    return 0;
}
