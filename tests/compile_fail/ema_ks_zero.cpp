// expect: SlowTimeEma: K_s must be at least 1
// A float SlowTimeEma of length zero.
#include "batdeck/dsp/ema.hpp"

int main() {
    batdeck::SlowTimeEma<float, 8, 0> ema;
    (void)ema;
    return 0;
}
