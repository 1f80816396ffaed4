#!/bin/sh
# Build the benchmark's C++ OpenRTM-aist peer (bench/cxx/bench_peer.cpp), the C++
# side of the put floor (bench/cxx/floor.cpp) and a C++ consumer of com_tool_ctrl for
# the interop tests (bench/cxx/tool_client.cpp) against an OpenRTM-aist C++ 1.2 or 2.x
# that you installed yourself; nothing of OpenRTM is in this repository.
#
#   bench/cxx/build.sh [PREFIX]
#
# PREFIX: OpenRTM's install prefix (the directory with include/openrtm-X.Y and lib/);
# default $OPENRTM_CXX_PREFIX, else /opt/openrtm-cxx. The compiler flags come from
# OpenRTM's own pkg-config file there (2.x: openrtm2.pc, 1.2: openrtm-aist.pc), so the
# peer uses the omniORB that OpenRTM was built with. Output:
# bench/cxx/build/bench-peer-cxx, bench-floor-cxx and bench-tool-client-cxx (with an
# rpath to PREFIX's libraries), the client's stubs in idl/ and build-info.txt beside
# them. CXX overrides the compiler (default: the one OpenRTM was built with, else c++).
#
# Then: python -m bench --peer cxx (docs/benchmarks.md).
set -eu

here=$(cd "$(dirname "$0")" && pwd)
prefix=${1:-${OPENRTM_CXX_PREFIX:-/opt/openrtm-cxx}}
if [ ! -d "$prefix" ]; then
    echo "build.sh: no OpenRTM-aist C++ installation at $prefix (give its prefix)" >&2
    exit 2
fi
# OpenRTM 2.x installs openrtm2.pc, 1.x openrtm-aist.pc
pcfile=$(find "$prefix/lib" "$prefix/lib64" "$prefix/share" \( -name openrtm2.pc -o \
         -name openrtm-aist.pc \) 2>/dev/null | head -n 1)
if [ -z "$pcfile" ]; then
    echo "build.sh: $prefix has no openrtm2.pc or openrtm-aist.pc (is it an OpenRTM-aist C++ install?)" >&2
    exit 2
fi
PKG_CONFIG_PATH=$(dirname "$pcfile")
export PKG_CONFIG_PATH
pc=$(basename "$pcfile" .pc)
version=$(pkg-config --modversion "$pc")
# 1.2's headers declare dynamic exception specifications, which C++17 removed
case "$version" in
    2.*) std=c++17 rtm_libraries="-lRTC2" ;;
    1.2.*) std=gnu++14 rtm_libraries="-lRTC -lcoil" ;;
    *) echo "build.sh: OpenRTM-aist $version at $prefix; the peer needs 1.2 or 2.x" >&2; exit 2 ;;
esac
cxx=${CXX:-$(pkg-config --variable=rtm_cxx "$pc")}
command -v "$cxx" >/dev/null 2>&1 || cxx=c++
# OpenRTM's include directories as system ones: their headers' warnings (over a hundred
# with 1.2) are not the peer's
cflags=$(pkg-config --variable=rtm_cflags "$pc" | sed 's/\(^\| \)-I/\1-isystem /g')
# The libraries: OpenRTM's own (in the .pc's directory's parent) and the ORB's and the
# system's as the .pc lists them; 2.1's list also holds CMake names (Threads::Threads,
# "dl;rt") and library names that 2.1 does not install (rtmCamera), so only the -L
# options and the ORB's and system libraries are taken from it.
libdir=$(dirname "$(dirname "$pcfile")")
libs=$rtm_libraries
for item in $(pkg-config --variable=rtm_libs "$pc" | tr ';' ' '); do
    case "$item" in
        -L*|-lomni*|-luuid|-lpthread|-ldl|-lrt) libs="$libs $item" ;;
    esac
done

# The client's com_tool_ctrl stubs, by the omniidl of the ORB OpenRTM was built with (its
# stubs must match that library's version; a Python environment may hold another omniidl)
omniidl=$(pkg-config --variable=prefix omniORB4 2>/dev/null || true)/bin/omniidl
[ -x "$omniidl" ] || omniidl=$(pkg-config --variable=rtm_idlc "$pc")
mkdir -p "$here/build/idl"
"$omniidl" -bcxx -C"$here/build/idl" "$here/../../idl/ComToolCtrl.idl"

for program in bench_peer:bench-peer-cxx floor:bench-floor-cxx tool_client:bench-tool-client-cxx; do
    sources="$here/${program%%:*}.cpp"
    [ "${program%%:*}" = tool_client ] && sources="$sources $here/build/idl/ComToolCtrlSK.cc"
    # shellcheck disable=SC2086  # the flag and source lists are meant to split
    "$cxx" -std=$std -O2 -Wall -Wextra -o "$here/build/${program#*:}" $sources \
        -I"$here/build/idl" $cflags -L"$libdir" -Wl,-rpath,"$libdir" $libs -lpthread
done
{
    echo "openrtm_version=$version"
    echo "openrtm_prefix=$prefix"
    echo "orb=$(pkg-config --variable=rtm_orb "$pc")"
    echo "compiler=$("$cxx" --version | head -n 1)"
} > "$here/build/build-info.txt"
echo "built bench-peer-cxx, bench-floor-cxx and bench-tool-client-cxx in $here/build (OpenRTM-aist $version at $prefix)"
