#!/usr/bin/env bash
# Compile check of the BatDeck Crazyflie app's portable part, for the Crazyflie's STM32F405.
#
#   examples/crazyflie/ci/check.sh [--no-host]
#
# 1. Compiles the translation units that need neither the Crazyflie firmware nor SonicLib
#    (app_instance.cpp: the objects in static storage, the sensor port, the OA app, the
#    sensing loop; soniclib_bus.cpp: the SonicLib calls; icu_bsp.c: SonicLib's board
#    support) with arm-none-eabi-g++/gcc and the firmware's flags (-Os -Werror -Wall
#    -Wdouble-promotion -Wmissing-braces -fno-exceptions ...), plus the -std=gnu++20
#    -fno-rtti the app's Kbuild adds for C++. SonicLib and usecTimestamp come from the stub
#    headers in ci/stubs (declarations only).
# 2. Fails when an object needs the heap, exceptions, RTTI, guard variables or double
#    arithmetic (malloc/free/_sbrk, operator new/delete, __cxa_*, _Unwind_*, typeinfo,
#    __aeabi_d*, __aeabi_f2d, ...), and prints the undefined symbols (what the firmware
#    and SonicLib must provide), the static RAM and the largest stack frames.
#    No object may need a global constructor (.init_array, _GLOBAL__sub_I_*).
# 3. Unless --no-host: builds ci/host_check.cpp with the host compiler (ASan/UBSan) and runs it:
#    the port, the flight rules and the setpoint conversion against a fake SonicLib bus.
#
# Environment: ARM_PREFIX (default arm-none-eabi-), HOST_CXX (default c++),
#              OUT (default <repo>/build/crazyflie-ci).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
app="$(cd "$here/.." && pwd)"
root="$(cd "$app/../.." && pwd)"
out="${OUT:-$root/build/crazyflie-ci}"
prefix="${ARM_PREFIX:-arm-none-eabi-}"
host=1
[ "${1:-}" = "--no-host" ] && host=0

mkdir -p "$out/m4"
cxx="${prefix}g++"
command -v "$cxx" >/dev/null || {
    echo "error: $cxx not found (Debian: apt-get install -y gcc-arm-none-eabi" \
        "libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib)" >&2
    exit 1
}

# The Crazyflie firmware's flags for C++ (tools/kbuild/Makefile.kbuild, Makefile) and the
# app's own (src/cxx/Kbuild).
# (as in the command lines of a real build: build/.../.app_main.o.cmd)
flags=(
    -D__firmware__ -fno-exceptions -Wall -Wmissing-braces -fno-strict-aliasing
    -ffunction-sections -fdata-sections -Wdouble-promotion -DCRAZYFLIE_FW
    -fno-delete-null-pointer-checks -Wno-unused-but-set-variable -Wno-unused-const-variable
    -fomit-frame-pointer -fno-strict-overflow -fconserve-stack -Werror=date-time
    -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -fno-math-errno
    -DARM_MATH_CM4 -D__FPU_PRESENT=1 -mfp16-format=ieee
    -Wno-array-bounds -Wno-stringop-overread -Wno-stringop-overflow
    -DSTM32F4XX -DSTM32F40_41xxx -DHSE_VALUE=8000000 -DUSE_STDPERIPH_DRIVER
    -Os -Werror
    -std=gnu++20 -fno-rtti -DDECK_SPI_MODE3
    -fstack-usage
)
includes=(-I"$root/include" -I"$app/src/include" -I"$app/src/cxx" -I"$here/stubs")
units=(app_instance soniclib_bus)

# Every variant of the app: the paper's one sensor, and the several-sensor app (issue 13) with
# and without the Multi-ranger (BATDECK_SENSOR_COUNT, BATDECK_MULTIRANGER: README.md).
variants=(
    "one-sensor:"
    "multiranger:-DBATDECK_MULTIRANGER=1"
    "x4:-DBATDECK_SENSOR_COUNT=4"
    "x4-multiranger:-DBATDECK_SENSOR_COUNT=4 -DBATDECK_MULTIRANGER=1"
)
for variant in "${variants[@]}"; do
name="${variant%%:*}"
read -r -a vflags <<<"${variant#*:}"
vout="$out/m4/$name"
mkdir -p "$vout"
echo "VARIANT $name ${vflags[*]:-}"
for u in "${units[@]}"; do
    echo "M4  src/cxx/$u.cpp"
    "$cxx" "${flags[@]}" "${vflags[@]}" "${includes[@]}" -c "$app/src/cxx/$u.cpp" -o "$vout/$u.o"
done
objs=("${units[@]/#/$vout/}")
objs=("${objs[@]/%/.o}")

# The SonicLib board support is C and includes no firmware header either: the firmware's C
# flags (-std=gnu11 instead of the C++ ones).
cflags=("${flags[@]/-std=gnu++20/-std=gnu11}")
cflags=("${cflags[@]/-fno-rtti/-Werror=implicit-int}")
echo "M4  src/icu_bsp.c"
"${prefix}gcc" "${cflags[@]}" "${vflags[@]}" -I"$app/src/include" -I"$here/stubs" -c "$app/src/icu_bsp.c" \
    -o "$vout/icu_bsp.o"
objs+=("$vout/icu_bsp.o")

# Forbidden runtime: heap, exceptions, RTTI, guard variables, double soft-float, errno.
forbidden='^(malloc|calloc|realloc|free|_sbrk|_malloc_r|_free_r|__errno|_Znw.*|_Zna.*|_Zdl.*|_Zda.*|__cxa_.*|_Unwind_.*|__gxx_personality.*|_ZTI.*|_ZTS.*|__aeabi_d.*|__aeabi_f2d|__aeabi_[il2u]*2d|__aeabi_ul2d|__aeabi_l2d)$'
defined="$("${prefix}nm" --defined-only "${objs[@]}" | awk 'NF == 3 { print $3 }' | sort -u)"
undefined="$("${prefix}nm" -u "${objs[@]}" | awk 'NF == 2 { print $2 }' | sort -u |
    comm -23 - <(echo "$defined"))"
bad="$(grep -E "$forbidden" <<<"$undefined" || true)"
if [ -n "$bad" ]; then
    echo "error: forbidden symbols referenced by the app's objects:" >&2
    echo "$bad" >&2
    exit 1
fi
# No global constructor: the firmware runs none, so a namespace-scope object that needs one
# would stay unconstructed (every library type is constexpr-constructible; see
# tests/hal/constinit_test.cpp).
ctors="$("${prefix}objdump" -h "${objs[@]}" | grep -E '\.(init_array|ctors|preinit_array)' || true)"
ctors+="$("${prefix}nm" "${objs[@]}" | grep -E '_GLOBAL__sub_I_' || true)"
if [ -n "$ctors" ]; then
    echo "error: the app's objects need a global constructor:" >&2
    echo "$ctors" >&2
    exit 1
fi
echo "undefined symbols (provided by the firmware, SonicLib, icu_board.c and libgcc/newlib):"
sed 's/^/    /' <<<"$undefined"
"${prefix}size" -t "${objs[@]}"
echo "largest stack frames (bytes):"
# sed reads all of its input: head would close the pipe early, and with pipefail the SIGPIPE
# that sort then gets would fail the check (exit 141)
cat "$vout"/*.su | sort -t$'\t' -k2 -n -r | sed -n '1,8s/^/    /p'

done

# 4. The app's Makefile against a stand-in of the firmware's make (ci/fake-firmware): the SPI
#    mode define reaches the firmware however EXTRA_CFLAGS is passed (command line,
#    environment, not at all), BATDECK_SPI_MODE3=0 drops it, and `make clean` removes the
#    objects Kbuild leaves next to the app's sources.
if command -v make >/dev/null; then
    fw="$here/fake-firmware"
    mk=(make --no-print-directory -C "$app" CRAZYFLIE_BASE="$fw" SONICLIB_DIR="$here/stubs")
    spi_mode3() { # prints the firmware make's command line of a dry run, checks the define
        local want="$1"
        shift
        local line
        line="$("$@" -n all | grep -- "-C $fw" | head -n 1)"
        if [ "$want" = yes ] && ! grep -q -- "-DDECK_SPI_MODE3" <<<"$line"; then
            echo "error: DECK_SPI_MODE3 lost: $*" >&2
            echo "$line" >&2
            exit 1
        fi
        if [ "$want" = no ] && grep -q -- "-DDECK_SPI_MODE3" <<<"$line"; then
            echo "error: DECK_SPI_MODE3 kept although BATDECK_SPI_MODE3=0: $*" >&2
            exit 1
        fi
    }
    echo "MAKE DECK_SPI_MODE3 with and without EXTRA_CFLAGS"
    spi_mode3 yes "${mk[@]}"
    spi_mode3 yes "${mk[@]}" EXTRA_CFLAGS="-DBATDECK_INT1_IO=4"
    spi_mode3 yes env EXTRA_CFLAGS="-DBATDECK_INT1_IO=4" "${mk[@]}"
    spi_mode3 yes "${mk[@]}" EXTRA_CFLAGS="-DDECK_SPI_MODE3"
    spi_mode3 no "${mk[@]}" BATDECK_SPI_MODE3=0 EXTRA_CFLAGS="-DX"
    grep -q -- '-DBATDECK_INT1_IO=4' <<<"$("${mk[@]}" -n all EXTRA_CFLAGS=-DBATDECK_INT1_IO=4)" || {
        echo "error: the user's EXTRA_CFLAGS did not reach the firmware" >&2
        exit 1
    }

    echo "MAKE clean removes the app's objects"
    copy="$out/app-copy"
    rm -rf "$copy"
    mkdir -p "$copy"
    cp -R "$app/." "$copy/"
    rm -rf "$copy/build"
    touch "$copy/src/icu_board.o" "$copy/src/.icu_board.o.cmd" "$copy/src/cxx/app_main.o" \
        "$copy/src/cxx/.app_main.o.d" "$copy/src/built-in.o" "$copy/built-in.o"
    # SonicLib as a symlink (README.md allows it): its objects lie in the link's target
    rm -rf "$copy/soniclib" "$out/soniclib-target"
    mkdir -p "$out/soniclib-target/invn/soniclib"
    touch "$out/soniclib-target/invn/soniclib/ch_api.o" "$out/soniclib-target/invn/soniclib/.ch_api.o.cmd" \
        "$out/soniclib-target/invn/soniclib/ch_api.c"
    ln -s "$out/soniclib-target" "$copy/soniclib"
    make --no-print-directory -s -C "$copy" CRAZYFLIE_BASE="$fw" SONICLIB_DIR="$here/stubs" \
        BATDECK_ROOT="$root" clean >/dev/null
    left="$(find -L "$copy" \( -name '*.o' -o -name '.*.cmd' -o -name '.*.d' \) -print)"
    if [ -n "$left" ]; then
        echo "error: make clean left the app's objects:" >&2
        echo "$left" >&2
        exit 1
    fi
    [ -f "$copy/src/icu_board.c" ] && [ -f "$out/soniclib-target/invn/soniclib/ch_api.c" ] || {
        echo "error: make clean removed a source" >&2
        exit 1
    }
    rm -rf "$copy" "$out/soniclib-target"

    echo "CPP INT1 pin choices (src/batdeck_board.h)"
    for io in 2 4; do
        "${prefix}gcc" -E -dM -DBATDECK_INT1_IO=$io "$app/src/batdeck_board.h" |
            grep -q "BATDECK_INT1_EXTI_CALLBACK EXTI$([ $io = 2 ] && echo 5 || echo 12)_Callback" || {
            echo "error: BATDECK_INT1_IO=$io does not select its EXTI line" >&2
            exit 1
        }
    done
    for n in 2 3 4; do
        "${prefix}gcc" -E -DBATDECK_SENSOR_COUNT=$n "$app/src/batdeck_board.h" >/dev/null || {
            echo "error: BATDECK_SENSOR_COUNT=$n: the default pins are refused" >&2
            exit 1
        }
    done
    if "${prefix}gcc" -E -DBATDECK_SENSOR_COUNT=2 -DBATDECK_INT1_S1_IO=2 \
        "$app/src/batdeck_board.h" >/dev/null 2>&1; then
        echo "error: two sensors on one INT1 line (EXTI line 5) were accepted" >&2
        exit 1
    fi
    if "${prefix}gcc" -E -DBATDECK_SENSOR_COUNT=5 "$app/src/batdeck_board.h" >/dev/null 2>&1; then
        echo "error: five sensors were accepted" >&2
        exit 1
    fi
    if "${prefix}gcc" -E -DBATDECK_INT1_IO=3 "$app/src/batdeck_board.h" >/dev/null 2>&1; then
        echo "error: INT1 on IO3 (EXTI line 4, the syslink flow-control pin's) was accepted" >&2
        exit 1
    fi
    # the Loco deck's driver (cf2_defconfig) owns EXTI line 11 (RX1), line 5 (IO2) with its
    # alternative pins: the fourth sensor's default INT1 must then be refused, not fail to link
    loco=(-DCONFIG_DECK_LOCO=1)
    "${prefix}gcc" -E "${loco[@]}" -DBATDECK_SENSOR_COUNT=3 "$app/src/batdeck_board.h" >/dev/null || {
        echo "error: three sensors refused although the Loco driver's line 11 is not used" >&2
        exit 1
    }
    for refused in "-DBATDECK_SENSOR_COUNT=4" "-DCONFIG_DECK_LOCODECK_USE_ALT_PINS=1" \
        "-DBATDECK_INT1_IO=4 -DBATDECK_SENSOR_COUNT=2 -DBATDECK_INT1_S1_IO=11"; do
        # shellcheck disable=SC2086 # the flags are words
        if "${prefix}gcc" -E "${loco[@]}" $refused "$app/src/batdeck_board.h" >/dev/null 2>&1; then
            echo "error: an INT1 on the Loco deck driver's EXTI line was accepted ($refused)" >&2
            exit 1
        fi
    done
    "${prefix}gcc" -E -DBATDECK_SENSOR_COUNT=4 "$app/src/batdeck_board.h" >/dev/null || {
        echo "error: four sensors refused without the Loco deck's driver" >&2
        exit 1
    }
fi

if [ "$host" = 1 ]; then
    hcxx="${HOST_CXX:-c++}"
    echo "HOST host_check.cpp"
    "$hcxx" -std=c++20 -O1 -g -Wall -Wextra -Wpedantic -Werror -Wdouble-promotion \
        -fsanitize=address,undefined -fno-sanitize-recover=all \
        -I"$root/include" -I"$app/src/include" -I"$app/src/cxx" \
        "$here/host_check.cpp" -o "$out/host_check"
    "$out/host_check"
fi
echo "crazyflie app check: OK"
