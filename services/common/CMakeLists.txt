# The shared main() of the thin services: flags, config validation, bus participant, run, stop.
pitsense_library(NAME service PUBLIC_LIBS pitsense::bus pitsense::io pitsense::config)
