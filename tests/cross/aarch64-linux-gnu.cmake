# CMake toolchain: Debian's aarch64 cross compiler (g++-aarch64-linux-gnu), arm64 libraries from
# Debian multiarch (/usr/lib/aarch64-linux-gnu), binaries run through qemu-user (also by CTest
# and gtest_discover_tests, via CMAKE_CROSSCOMPILING_EMULATOR). Used by tests/cross/run.sh.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
# The arm64 loader and libraries are the multiarch ones in /lib/aarch64-linux-gnu (libc6:arm64):
# qemu-aarch64 -L /usr/aarch64-linux-gnu would mix the cross package's ld.so with that libc.so.6,
# and a mismatched pair hangs at start-up.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64)
