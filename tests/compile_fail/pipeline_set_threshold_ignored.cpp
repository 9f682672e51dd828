// expect: (ignoring return value|unused-result|nodiscard)
// set_threshold() can refuse (and then keeps the old threshold): ignoring it is an error.
#pragma GCC diagnostic error "-Wunused-result"
#include "batdeck/dsp/pipeline.hpp"

int main() {
    batdeck::reference_pipeline p;
    p.set_threshold(8000.0F);
    return 0;
}
