#!/bin/sh
# ensure-deps.sh WHAT... - make sure the Debian packages a target needs are
# present, for the host or, with CROSS_COMPILE set, for the target
# architecture (through Debian multiarch). As root it installs them with
# apt-get; otherwise it prints the exact commands and fails.
#   cmocka    -> what `make check` needs: libcmocka-dev, python3 (the
#                core's call check), libv4l-dev
#                (libv4l2: fxd-cam and test_cam; without it the Makefile's
#                V4L2=auto leaves them out) and libpng-dev (PNG I/O and
#                its tests), with pkg-config to find them. For a cross
#                build they are the target's (libcmocka-dev:ARCH,
#                libv4l-dev:ARCH, libpng-dev:ARCH, ARCH arm64 or armhf,
#                the architecture added with dpkg --add-architecture when
#                it is not yet), checked with the cross compiler (cmocka)
#                and with pkg-config for the target
#                (PKG_CONFIG_LIBDIR=/usr/lib/TRIPLET/pkgconfig:/usr/share/pkgconfig,
#                TRIPLET = CROSS_COMPILE without its final '-'), plus the
#                cross compiler, its libc, and qemu-user to run the tests.
#                Always the host's libopencv-dev and g++ as well: the
#                OpenCV reference of test_lens_opencv runs on the build
#                machine (and fxd-bench compares with cv::remap on the host)
#   firmware  -> the bare-metal and aarch64 compilers `make firmware` uses
#                (gcc-arm-none-eabi, libnewlib-arm-none-eabi,
#                gcc-aarch64-linux-gnu) and python3
#   fuzz      -> clang and libclang-rt-14-dev (libFuzzer and the sanitizer
#                runtimes `make fuzz` links) and libpng-dev (fuzz_png)
#   valgrind  -> valgrind (memcheck for `make check-valgrind`; host only)
set -u
cc=${CC:-cc}
cross=${CROSS_COMPILE:-}
arch=""
pkgs=""
# add PKG: queue a package once
add() { case " $pkgs " in *" $1 "*) ;; *) pkgs="$pkgs $1" ;; esac; }
# tpc ARGS: pkg-config for the target (the host's without CROSS_COMPILE)
tpc() {
  if [ -n "$cross" ]; then
    PKG_CONFIG_LIBDIR="/usr/lib/${cross%-}/pkgconfig:/usr/share/pkgconfig" pkg-config "$@"
  else
    pkg-config "$@"
  fi
}
if [ -n "$cross" ]; then
  case "$cross" in
    aarch64-linux-gnu-) arch=arm64; qemu=qemu-aarch64 ;;
    arm-linux-gnueabihf-) arch=armhf; qemu=qemu-arm ;;
    *) echo "ensure-deps: no package list for CROSS_COMPILE=$cross; install cmocka, libv4l2 and libpng for it yourself" >&2; exit 0 ;;
  esac
  command -v "${cross}gcc" >/dev/null 2>&1 || { add "gcc-${cross%-}"; add "libc6-dev-$arch-cross"; }
  command -v "$qemu" >/dev/null 2>&1 || add "qemu-user"
fi
for what in "$@"; do
  case "$what" in
    cmocka)
      printf '#include <stdarg.h>\n#include <stddef.h>\n#include <setjmp.h>\n#include <stdint.h>\n#include <cmocka.h>\nint main(void){return 0;}\n' \
        | $cc -x c - -o /dev/null -lcmocka >/dev/null 2>&1 \
        || add "libcmocka-dev${arch:+:$arch}"
      command -v pkg-config >/dev/null 2>&1 || add pkg-config
      command -v python3 >/dev/null 2>&1 || add python3
      tpc --exists libv4l2 2>/dev/null || add "libv4l-dev${arch:+:$arch}"
      tpc --exists libpng 2>/dev/null || add "libpng-dev${arch:+:$arch}"
      pkg-config --exists opencv4 2>/dev/null || add "libopencv-dev"
      command -v g++ >/dev/null 2>&1 || add "g++" ;;
    firmware)
      command -v arm-none-eabi-gcc >/dev/null 2>&1 || add "gcc-arm-none-eabi"
      [ -f /usr/lib/arm-none-eabi/newlib/thumb/v7e-m/nofp/libc.a ] \
        || add "libnewlib-arm-none-eabi"
      command -v aarch64-linux-gnu-gcc >/dev/null 2>&1 || add "gcc-aarch64-linux-gnu"
      command -v python3 >/dev/null 2>&1 || add "python3" ;;
    fuzz)
      command -v clang >/dev/null 2>&1 || add "clang"
      printf 'int LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n);\nint LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n){(void)d;(void)n;return 0;}\n' \
        | clang -x c - -fsanitize=fuzzer,address,undefined -o /dev/null >/dev/null 2>&1 \
        || add "libclang-rt-14-dev"
      pkg-config --exists libpng 2>/dev/null || add "libpng-dev" ;;
    valgrind)
      command -v valgrind >/dev/null 2>&1 || add "valgrind" ;;
    *) echo "ensure-deps: unknown dependency '$what'" >&2; exit 2 ;;
  esac
done
[ -z "$pkgs" ] && exit 0
addarch=""
[ -n "$arch" ] && ! dpkg --print-foreign-architectures 2>/dev/null | grep -qx "$arch" && addarch=yes
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "ensure-deps: installing$pkgs" >&2
  [ -n "$addarch" ] && { dpkg --add-architecture "$arch" || exit 1; }
  apt-get update -q >&2 || exit 1
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $pkgs >&2 || exit 1
  exit 0
fi
echo "ensure-deps: missing packages. Run:" >&2
[ -n "$addarch" ] && echo "  sudo dpkg --add-architecture $arch" >&2
echo "  sudo apt-get update && sudo apt-get install -y --no-install-recommends$pkgs" >&2
exit 1
