# cmake -DIN=plots.py -DOUT=plots_script.cpp -P embed.cmake: the script as a C++ string constant.
file(READ ${IN} content HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${content}")
file(WRITE ${OUT} "// Generated from services/report/plots.py by embed.cmake.\n#include <string_view>\nnamespace pitsense::report {\nstatic const char kBytes[] = {${bytes} '\\0'};\nextern const std::string_view kPlotsScript;\nconst std::string_view kPlotsScript(kBytes, sizeof(kBytes) - 1);\n}\n")
