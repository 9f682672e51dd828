// expect: EchoPipeline: K_s must be at least 1
// EchoPipeline with K_s = 0: there is no slow-time filter of length zero (1 = off).
#include "batdeck/dsp/pipeline.hpp"

int main() {
    batdeck::EchoPipeline<340, 0> p;
    (void)p;
    return 0;
}
