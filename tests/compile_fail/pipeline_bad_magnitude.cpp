// expect: EchoPipeline: Magnitude must be callable with an IqSample
// EchoPipeline with a magnitude stage that does not take I/Q samples.
#include "batdeck/dsp/pipeline.hpp"

struct NotAMagnitude {
    using value_type = float;
    float operator()(int) const noexcept { return 0.0F; }
};

int main() {
    batdeck::EchoPipeline<340, 3, 20, 1, NotAMagnitude, float> p;
    (void)p;
    return 0;
}
