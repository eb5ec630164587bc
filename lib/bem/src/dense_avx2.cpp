// dense.h on an Eigen of its own, built for AVX2 + FMA (this file only: CMakeLists.txt). Every
// Eigen symbol here is renamed to EigenAvx2, so that none of this build's template instances
// can stand in for the baseline ones the rest of efish has (one definition per name, and the
// linker keeps any one of them). Eigen's products here are serial (EIGEN_DONT_PARALLELIZE).
// Only Eigen is included here, and tests/bem's DenseAvx2 test checks that this object file
// defines nothing outside EigenAvx2 and dense_avx2 that another file could share.
#include "dense.h"  // no Eigen, no std: only the declarations

#define Eigen EigenAvx2
#define EFISH_DENSE_NAMESPACE dense_avx2
#include "dense_impl.h"
