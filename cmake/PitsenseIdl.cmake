# pitsense_idl_generate(ROOT <dir> FILES <rel/path/A.idl> ...)
#
# IDL is a build input (STYLE §6): turns each IDL file (paths relative to ROOT, ROS 2 layout
# <pkg>/msg/<Name>.idl) into generated code for both DDS vendors at build time, like Cyclone's
# idlc_generate():
#   pitsense::idl_cyclone  static lib, C from `idlc`        (headers <pkg>/msg/<Name>.h)
#   pitsense::idl_fastdds  static lib, C++ from `fastddsgen` (headers <pkg>/msg/<Name>.h,
#                                                             <pkg>/msg/<Name>PubSubTypes.h)
# Generated code lives only in the build tree. Only common/bus may link these targets (the
# include directories are PUBLIC on the idl targets, so link them PRIVATE).
set_property(GLOBAL APPEND PROPERTY JOB_POOLS fastddsgen=1)

function(pitsense_idl_generate)
  cmake_parse_arguments(A "" "ROOT" "FILES" ${ARGN})
  find_program(PITSENSE_IDLC idlc REQUIRED)
  find_program(PITSENSE_FASTDDSGEN fastddsgen REQUIRED)
  find_package(CycloneDDS REQUIRED)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)

  set(cy_out ${CMAKE_CURRENT_BINARY_DIR}/cyclone)
  set(fa_out ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
  set(fa_tmp ${CMAKE_CURRENT_BINARY_DIR}/fastdds_tmp)
  set(all_idl "")
  foreach(rel IN LISTS A_FILES)
    list(APPEND all_idl ${A_ROOT}/${rel})
  endforeach()
  set(cy_sources "")
  set(fa_sources "")
  foreach(rel IN LISTS A_FILES)
    get_filename_component(dir ${rel} DIRECTORY)
    get_filename_component(name ${rel} NAME_WE)
    set(idl ${A_ROOT}/${rel})
    # Cyclone: one idlc run per file; -b keeps the <pkg>/msg/ layout.
    set(cy_c ${cy_out}/${dir}/${name}.c)
    set(cy_h ${cy_out}/${dir}/${name}.h)
    add_custom_command(OUTPUT ${cy_c} ${cy_h}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${cy_out}
      COMMAND ${PITSENSE_IDLC} -b ${A_ROOT} -o ${cy_out} -I ${A_ROOT} ${idl}
      DEPENDS ${all_idl} VERBATIM
      COMMENT "idlc ${rel}")
    list(APPEND cy_sources ${cy_c})
    # Fast DDS: fastddsgen writes the file's own types and copies of every included type into
    # one flat folder, and in multi-file runs it skips the PubSubTypes of files with includes,
    # so run it per file into a private folder and keep only the file's own outputs.
    set(tmp ${fa_tmp}/${dir}/${name})
    set(outs ${fa_out}/${dir}/${name}.h ${fa_out}/${dir}/${name}.cxx
             ${fa_out}/${dir}/${name}PubSubTypes.h ${fa_out}/${dir}/${name}PubSubTypes.cxx)
    add_custom_command(OUTPUT ${outs}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${tmp} ${fa_out}/${dir}
      COMMAND sh ${CMAKE_SOURCE_DIR}/cmake/fastddsgen-retry.sh ${PITSENSE_FASTDDSGEN} ${tmp}/log.txt
              -replace -I ${A_ROOT} -d ${tmp} ${idl}
      COMMAND ${CMAKE_COMMAND} -E copy ${tmp}/${name}.h ${tmp}/${name}.cxx
              ${tmp}/${name}PubSubTypes.h ${tmp}/${name}PubSubTypes.cxx ${fa_out}/${dir}/
      DEPENDS ${all_idl} ${CMAKE_SOURCE_DIR}/cmake/fastddsgen-retry.sh VERBATIM
      JOB_POOL fastddsgen  # one at a time: concurrent runs crashed fastddsgen once in CI
      COMMENT "fastddsgen ${rel}")
    list(APPEND fa_sources ${fa_out}/${dir}/${name}.cxx ${fa_out}/${dir}/${name}PubSubTypes.cxx)
  endforeach()

  add_library(pitsense_idl_cyclone STATIC ${cy_sources})
  target_include_directories(pitsense_idl_cyclone PUBLIC ${cy_out})
  target_link_libraries(pitsense_idl_cyclone PUBLIC CycloneDDS::ddsc)
  target_compile_options(pitsense_idl_cyclone PRIVATE -w)  # generated code: not ours to lint
  set_target_properties(pitsense_idl_cyclone PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_library(pitsense::idl_cyclone ALIAS pitsense_idl_cyclone)

  add_library(pitsense_idl_fastdds STATIC ${fa_sources})
  target_include_directories(pitsense_idl_fastdds PUBLIC ${fa_out})
  target_link_libraries(pitsense_idl_fastdds PUBLIC fastcdr fastrtps)
  target_compile_options(pitsense_idl_fastdds PRIVATE -w)
  # Unity batches: the generated Fast DDS sources all parse the same heavy fastrtps headers;
  # compiling them in batches of 8 cuts the clean build of this target several times over.
  set_target_properties(pitsense_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON
    UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  add_library(pitsense::idl_fastdds ALIAS pitsense_idl_fastdds)
endfunction()
