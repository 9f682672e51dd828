// expect: EchoPipeline: Value must be batdeck::Mag16 or float
// EchoPipeline with a filter number type it does not support.
#include "batdeck/dsp/pipeline.hpp"

int main() {
    batdeck::EchoPipeline<340, 3, 20, 1, batdeck::SqrtfMagnitude, double> p;
    (void)p;
    return 0;
}
