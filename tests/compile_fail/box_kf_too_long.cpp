// expect: FastTimeBox: K_f above 64 is not supported
// A box longer than the ring index and the exact rounding allow.
#include "batdeck/dsp/box.hpp"

int main() {
    batdeck::FastTimeBox<float, 65> box;
    (void)box;
    return 0;
}
