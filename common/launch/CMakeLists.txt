# Pure launch-file model, parsing/validation and the restart/backoff policy. No process I/O
# here: the supervisor that forks and reaps lives in services/launch (pitsense::supervisor).
pitsense_library(NAME launch
  SOURCES src/launch_file.cpp src/restart.cpp
  PUBLIC_LIBS pitsense::core
  PRIVATE_LIBS pitsense::config)
