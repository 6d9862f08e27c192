# Cloud benchmark against PCL, Open3D and CGAL (only with -DPITSENSE_BUILD_BENCH=ON).
# Each peer library is isolated in its own translation unit.
find_package(PCL 1.13 REQUIRED COMPONENTS common filters features surface search kdtree)
find_package(Open3D REQUIRED)
find_package(CGAL REQUIRED)
find_package(TBB QUIET)
find_package(OpenMP REQUIRED)

add_library(cloud_bench_pcl OBJECT peers_pcl.cpp)
target_include_directories(cloud_bench_pcl PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(cloud_bench_pcl PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(cloud_bench_pcl PRIVATE Eigen3::Eigen)
target_compile_options(cloud_bench_pcl PRIVATE -O2 -Wno-error -w)

add_library(cloud_bench_o3d OBJECT peers_open3d.cpp)
target_link_libraries(cloud_bench_o3d PRIVATE Open3D::Open3D OpenMP::OpenMP_CXX)
target_compile_options(cloud_bench_o3d PRIVATE -O2 -Wno-error -w)

add_library(cloud_bench_cgal OBJECT peers_cgal.cpp)
target_link_libraries(cloud_bench_cgal PRIVATE CGAL::CGAL Eigen3::Eigen)
if(TBB_FOUND)
  target_link_libraries(cloud_bench_cgal PRIVATE TBB::tbb)
  target_compile_definitions(cloud_bench_cgal PRIVATE CGAL_LINKED_WITH_TBB)
endif()
target_compile_options(cloud_bench_cgal PRIVATE -O2 -Wno-error -w)

add_executable(cloud_bench bench_cloud.cpp)
target_include_directories(cloud_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/cloud)
target_compile_definitions(cloud_bench PRIVATE PITSENSE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(cloud_bench PRIVATE -O2)
target_link_libraries(cloud_bench PRIVATE pitsense::cloud
  cloud_bench_pcl cloud_bench_o3d cloud_bench_cgal
  ${PCL_LIBRARIES} Open3D::Open3D CGAL::CGAL OpenMP::OpenMP_CXX)
if(TBB_FOUND)
  target_link_libraries(cloud_bench PRIVATE TBB::tbb)
endif()
