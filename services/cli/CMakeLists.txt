# `pitsense <sub> args...` runs `pitsense-<sub>` from the directory of the pitsense binary.
add_executable(pitsense main.cpp)
