// expect: FastTimeBox: K_f must be at least 1
// FastTimeBox of length zero.
#include "batdeck/dsp/box.hpp"

int main() {
    batdeck::FastTimeBox<batdeck::Mag16, 0> box;
    (void)box;
    return 0;
}
