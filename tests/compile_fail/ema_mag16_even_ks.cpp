// expect: SlowTimeEma<Mag16>: K_s must be odd or a power of two
// SlowTimeEma<Mag16> with K_s = 6: no division-free exact rounding for an even non-power of two.
#include "batdeck/dsp/ema.hpp"

int main() {
    batdeck::SlowTimeEma<batdeck::Mag16, 8, 6> ema;
    (void)ema;
    return 0;
}
