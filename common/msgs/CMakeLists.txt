# Domain message types: plain C++ structs mirroring the IDL contract (idl/). Algorithms and
# services see only these; common/bus converts them to and from the generated wire types.
pitsense_library(NAME msgs PUBLIC_LIBS pitsense::core)
