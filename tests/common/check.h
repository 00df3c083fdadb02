/*
 * check.h - what the numeric suites assert with: M_PI where <math.h> has
 * none (-std=c99), DEG, and ASSERT_NEAR, which prints both sides and the
 * difference when it fails. Include it after <cmocka.h>.
 */
#ifndef FXD_TEST_CHECK_H
#define FXD_TEST_CHECK_H

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define DEG (M_PI / 180)

/* |a - b| <= tol; a, b and tol are evaluated once. */
#define ASSERT_NEAR(a, b, tol)                                                         \
    do {                                                                               \
        double a_ = (a), b_ = (b), t_ = (tol);                                         \
        if (!(fabs(a_ - b_) <= t_))                                                    \
            print_error("%s = %.17g, %s = %.17g, |diff| = %.3g > %.3g\n", #a, a_, #b, \
                        b_, fabs(a_ - b_), t_);                                        \
        assert_true(fabs(a_ - b_) <= t_);                                              \
    } while (0)

#endif /* FXD_TEST_CHECK_H */
