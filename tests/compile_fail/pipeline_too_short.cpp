// expect: EchoPipeline: N .samples per frame. must be in 2 .. 4096
// EchoPipeline with a single-sample frame.
#include "batdeck/dsp/pipeline.hpp"

int main() {
    batdeck::EchoPipeline<1, 3, 0> p;
    (void)p;
    return 0;
}
