# cmake -DIN=page.html -DOUT=web_page.cpp -P embed.cmake: the page as a C++ string constant.
file(READ ${IN} content HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${content}")
file(WRITE ${OUT} "// Generated from services/gateway/web/index.html by embed.cmake.\n#include \"web_page.hpp\"\nnamespace pitsense::gateway {\nstatic const char kBytes[] = {${bytes} '\\0'};\nconst std::string_view kIndexHtml(kBytes, sizeof(kBytes) - 1);\n}\n")
