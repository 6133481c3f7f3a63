// The no-allocation tests mean something only if the counter sees every way the code under test
// can allocate: operator new (plain and over-aligned), Eigen's dynamic matrices and C's malloc.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdlib>
#include <memory>
#include <vector>

#include "anpc_test/allocation_counter.hpp"

namespace {

// Keeps the compiler from removing an allocation whose result is never read.
void escape(const void* p) { asm volatile("" : : "g"(p) : "memory"); }

struct alignas(64) OverAligned {
  double values[8];
};

TEST(AllocationCounter, SeesEigenDynamicMatrices) {
  long count = 0;
  {
    anpc_test::AllocationCounter counter;
    Eigen::VectorXd v = Eigen::VectorXd::Constant(64, 1.0);
    escape(v.data());
    Eigen::MatrixXd m(7, 9);
    escape(m.data());
    count = counter.count();
  }
  EXPECT_EQ(count, 2);
}

TEST(AllocationCounter, SeesEigenTemporariesOfAnExpression) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Constant(20, 20, 0.5);
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(20, 2.0);
  Eigen::VectorXd y(20);
  long count = 0;
  {
    anpc_test::AllocationCounter counter;
    y = a * x;  // without noalias(), Eigen evaluates the product into a heap temporary
    escape(y.data());
    count = counter.count();
  }
  EXPECT_GE(count, 1);
  EXPECT_DOUBLE_EQ(y[0], 20.0);
}

TEST(AllocationCounter, SeesOperatorNewPlainArrayAndOverAligned) {
  long count = 0;
  {
    anpc_test::AllocationCounter counter;
    const auto one = std::make_unique<int>(3);
    escape(one.get());
    const auto many = std::make_unique<double[]>(100);
    escape(many.get());
    const auto aligned = std::make_unique<OverAligned>();
    escape(aligned.get());
    std::vector<double> v(17, 1.0);
    escape(v.data());
    count = counter.count();
  }
  EXPECT_EQ(count, 4);
}

TEST(AllocationCounter, SeesTheCAllocator) {
  long count = 0;
  {
    anpc_test::AllocationCounter counter;
    void* a = std::malloc(40);
    escape(a);
    void* b = std::calloc(5, 8);
    escape(b);
    a = std::realloc(a, 400);
    escape(a);
    void* c = std::aligned_alloc(64, 128);
    escape(c);
    count = counter.count();
    std::free(a);
    std::free(b);
    std::free(c);
  }
  EXPECT_EQ(count, 4);
}

TEST(AllocationCounter, CountsNothingForFixedSizeWorkOrOutsideItsScope) {
  Eigen::VectorXd outside = Eigen::VectorXd::Constant(10, 1.0);  // before: not counted
  escape(outside.data());
  long count = 0;
  {
    anpc_test::AllocationCounter counter;
    const Eigen::Matrix3d r = Eigen::Matrix3d::Identity() * 2.0;
    Eigen::Vector3d v = r * Eigen::Vector3d(1.0, 2.0, 3.0);
    escape(v.data());
    outside *= 2.0;
    escape(outside.data());
    count = counter.count();
  }
  EXPECT_EQ(count, 0);
}

}  // namespace
