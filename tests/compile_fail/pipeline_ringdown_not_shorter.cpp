// expect: EchoPipeline: the ringdown mask R must be shorter than the frame
// EchoPipeline whose ringdown mask covers the whole frame (R >= N): nothing could be detected.
#include "batdeck/dsp/pipeline.hpp"

int main() {
    batdeck::EchoPipeline<32, 3, 32> p;
    (void)p;
    return 0;
}
