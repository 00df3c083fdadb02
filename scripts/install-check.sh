#!/bin/sh
# install-check.sh - `make install` into a scratch DESTDIR, then build and
# run a program against the installed headers and library via pkg-config,
# statically and shared.
set -eu
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
make --no-print-directory -s install PREFIX=/usr DESTDIR="$tmp/root" >/dev/null
pc="$tmp/root/usr/lib/pkgconfig"
# With PREFIX=/usr the .pc names /usr/include and /usr/lib, which pkg-config
# drops as system directories before prefixing the sysroot: keep them.
export PKG_CONFIG_ALLOW_SYSTEM_CFLAGS=1 PKG_CONFIG_ALLOW_SYSTEM_LIBS=1
cat > "$tmp/t.c" <<'C'
#include <stdio.h>
#include <string.h>
#include <fxdewarp/mapfile.h>
#include <fxdewarp/status.h>
int main(void)
{
    printf("fxdewarp %s, crc %08x\n", fxd_version(), (unsigned)fxd_crc32(0, "123456789", 9));
    return strcmp(fxd_version(), FXD_VERSION_STRING) != 0;
}
C
cflags=$(PKG_CONFIG_SYSROOT_DIR="$tmp/root" PKG_CONFIG_LIBDIR="$pc" pkg-config --cflags fxdewarp)
libs=$(PKG_CONFIG_SYSROOT_DIR="$tmp/root" PKG_CONFIG_LIBDIR="$pc" pkg-config --libs fxdewarp)
static=$(PKG_CONFIG_SYSROOT_DIR="$tmp/root" PKG_CONFIG_LIBDIR="$pc" pkg-config --static --libs fxdewarp)
${CC:-cc} $cflags "$tmp/t.c" -o "$tmp/t-shared" $libs
LD_LIBRARY_PATH="$tmp/root/usr/lib" "$tmp/t-shared"
${CC:-cc} $cflags "$tmp/t.c" -o "$tmp/t-static" -Wl,-Bstatic $libs -Wl,-Bdynamic $static
"$tmp/t-static"
for f in usr/bin/fxd-map usr/bin/fxd-apply usr/include/fxdewarp/remap.h usr/lib/libfxdewarp.so.0; do
  [ -e "$tmp/root/$f" ] || { echo "install-check: $f missing" >&2; exit 1; }
done
echo "install-check: ok"
