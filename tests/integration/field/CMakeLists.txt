# deploy/config/field: every field config passes its service's --validate (the config reader
# with every key, range and enum checked), and deploy/launch/pipeline.yaml names them.
pitsense_require(field.PoseConfigIsValid TARGETS pitsense-pose)
add_test(NAME field.PoseConfigIsValid
  COMMAND pitsense-pose --validate --config ${CMAKE_SOURCE_DIR}/deploy/config/field/pose.yaml)
set_tests_properties(field.PoseConfigIsValid PROPERTIES LABELS "deploy;field" TIMEOUT 30)
pitsense_require(field.AssemblerConfigIsValid TARGETS pitsense-assembler)
add_test(NAME field.AssemblerConfigIsValid
  COMMAND pitsense-assembler --validate --config ${CMAKE_SOURCE_DIR}/deploy/config/field/assembler.yaml)
set_tests_properties(field.AssemblerConfigIsValid PROPERTIES LABELS "deploy;field" TIMEOUT 30)
pitsense_require(field.TimesyncConfigIsValid TARGETS pitsense-timesync)
# The password comes from the environment (never from the file): set for the check.
add_test(NAME field.TimesyncConfigIsValid
  COMMAND ${CMAKE_COMMAND} -E env PITSENSE_LMS_PASSWORD=field-check
    $<TARGET_FILE:pitsense-timesync> --validate
    --config ${CMAKE_SOURCE_DIR}/deploy/config/field/timesync.yaml)
set_tests_properties(field.TimesyncConfigIsValid PROPERTIES LABELS "deploy;field" TIMEOUT 30)
add_test(NAME field.PipelineLaunchFileUsesTheFieldConfigs
  COMMAND sh -c "grep -q 'config: deploy/config/field/pose.yaml' '${CMAKE_SOURCE_DIR}/deploy/launch/pipeline.yaml' && grep -q 'config: deploy/config/field/assembler.yaml' '${CMAKE_SOURCE_DIR}/deploy/launch/pipeline.yaml' && grep -q 'config: deploy/config/field/timesync.yaml' '${CMAKE_SOURCE_DIR}/deploy/launch/pipeline.yaml' && ! grep -n '# sim' '${CMAKE_SOURCE_DIR}/deploy/config/field/pose.yaml' '${CMAKE_SOURCE_DIR}/deploy/config/field/assembler.yaml' '${CMAKE_SOURCE_DIR}/deploy/config/field/timesync.yaml'")
set_tests_properties(field.PipelineLaunchFileUsesTheFieldConfigs PROPERTIES LABELS "deploy;field" TIMEOUT 10)
# pitsense-recorder has no config file: --validate checks its arguments, --config is refused (2).
pitsense_require(field.RecorderValidatesItsArguments TARGETS pitsense-recorder)
add_test(NAME field.RecorderValidatesItsArguments
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/recorder_validate.sh $<TARGET_FILE:pitsense-recorder>)
set_tests_properties(field.RecorderValidatesItsArguments PROPERTIES LABELS "deploy;field" TIMEOUT 30)
