# PCL's organized planar segmentation as the baseline of `drawerctl bench detect`. Its own target
# so that PCL headers (and PCL's Eigen alignment needs) stay out of everything else; never
# -march=native here (Debian's PCL is built for generic x86-64).
drawerbench_module(visionbaseline
  SOURCES pcl_baseline.cpp
  PUBLIC_DEPS DrawerBench::vision
  PRIVATE_DEPS pcl_common pcl_features pcl_segmentation)
