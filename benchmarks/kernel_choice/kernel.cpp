#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <Eigen/Dense>
namespace nb = nanobind;
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Arr2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Arr1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Out1 = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
double step(Arr2 J_, Arr2 Minv_, Arr1 nle_, Arr1 drift_, Arr2 R_, Arr1 a_, Out1 tau_) {
  const long m = J_.shape(0), nv = J_.shape(1);
  Eigen::Map<const Mat> J(J_.data(), m, nv), Minv(Minv_.data(), nv, nv), R(R_.data(), m, m);
  Eigen::Map<const Eigen::VectorXd> nle(nle_.data(), nv), drift(drift_.data(), m), a(a_.data(), m);
  Eigen::Map<Eigen::VectorXd> tau(tau_.data(), nv);
  Mat X = Minv * J.transpose();
  Mat A = J * X;
  Eigen::LLT<Mat> llt(A);
  Mat W = llt.solve(Mat::Identity(m, m));
  Eigen::VectorXd eta = W * (X.transpose() * nle - drift);
  Eigen::VectorXd f = R * (W * (R.transpose() * a)) + R * eta;
  tau = J.transpose() * (R.transpose() * f);
  return W(0, 0);
}
NB_MODULE(kernel_cpp, mod) { mod.def("step", &step); }
