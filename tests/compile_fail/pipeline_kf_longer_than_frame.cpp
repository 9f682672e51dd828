// expect: EchoPipeline: K_f cannot exceed the frame length N
// EchoPipeline whose box is longer than the frame.
#include "batdeck/dsp/pipeline.hpp"

int main() {
    batdeck::EchoPipeline<8, 3, 2, 9, batdeck::SqrtfMagnitude, float> p;
    (void)p;
    return 0;
}
