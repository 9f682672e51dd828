// expect: batdeck/host/recording\.hpp: No such file or directory
// The firmware library's include root (include/) holds no host code: a firmware translation unit
// that reaches for the host wing does not compile, whatever its path rules.
#include <batdeck/batdeck.hpp>
#include <batdeck/host/recording.hpp>

int main() { return 0; }
