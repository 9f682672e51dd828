// expect: EchoPipeline: K_f cannot exceed the frame length N
// EchoPipeline whose box is longer than the frame.
#include "batdeck/dsp/pipeline.hpp"

int main() {
    batdeck::EchoPipeline<8, batdeck::SqrtfMagnitude, float, 3, 9, 2> p;
    (void)p;
    return 0;
}
