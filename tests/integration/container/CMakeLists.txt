# Container tests: one container per service on a podman network, images from Debian packages
# (deploy/container/build.sh --prebuilt build/bin, cached by the hash of their inputs). Need root,
# podman, runc and mmdebstrap (deploy/install-deps.sh --containers); otherwise each test exits
# 77 = SKIP with the reason. Bash drivers; RUN_SERIAL: they time start-ups and deliveries.
# The images test comes first (fixture) so that its time is the image build's alone; a cold build
# (mmdebstrap, ~230 libraries installed) took 5.5-7.3 min at load 8-10 on 2 cores, hence its 900 s.
set(_ct_dir ${CMAKE_CURRENT_SOURCE_DIR})
pitsense_require(integration.container TARGETS pitsense pitsense-sim pitsense-timesync pitsense-pose
  pitsense-assembler pitsense-conditioner pitsense-recorder)

# pitsense_container_test(NAME script TIMEOUT s)
function(pitsense_container_test name script timeout)
  add_test(NAME integration.container.${name}
    COMMAND bash ${_ct_dir}/${script} ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set_tests_properties(integration.container.${name} PROPERTIES
    LABELS "integration;container" TIMEOUT ${timeout} SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  if(name STREQUAL "ImagesBuildFromDebianPackagesAndComeFromTheCacheTheSecondTime")
    set_tests_properties(integration.container.${name} PROPERTIES FIXTURES_SETUP container_images)
  else()
    set_tests_properties(integration.container.${name} PROPERTIES FIXTURES_REQUIRED container_images)
  endif()
endfunction()

pitsense_container_test(ImagesBuildFromDebianPackagesAndComeFromTheCacheTheSecondTime test_images.sh 900)
pitsense_container_test(EveryServiceInItsOwnContainerCloudsByteIdenticalToOneHost test_identity.sh 180)
pitsense_container_test(AssemblerContainerKilledAndRestartedLossReportedLaterSweepsComplete test_restart.sh 180)
pitsense_container_test(ReadOnlyRootNoCapabilitiesNonRootEveryServiceRuns test_hardened.sh 180)
pitsense_container_test(MissingConfigWrongXmlUnresolvablePeerFailFastWithClearError test_bad_input.sh 120)
