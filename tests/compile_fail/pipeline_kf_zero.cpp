// expect: EchoPipeline: K_f must be at least 1
// EchoPipeline with K_f = 0: a box of no samples has no mean (1 = off).
#include "batdeck/dsp/pipeline.hpp"

int main() {
    batdeck::EchoPipeline<340, 3, 20, 0> p;
    (void)p;
    return 0;
}
