// The continuous extension of one accepted Dormand-Prince substep (DOPRI5's dense
// output of order 4: Hairer, Norsett & Wanner, Solving ODEs I, II.6; the coefficients
// of their dopri5.f, CONTD5). Per component q of the state (x, y, u, v), on the
// substep [t0, t0 + h] with theta = (t - t0) / h:
//   y_q(theta) = c0 + theta (c1 + (1 - theta) (c2 + theta (c3 + (1 - theta) c4))).
// integrator.hpp fills it, segment.hpp evaluates it along a curved path.
#pragma once

namespace bedload {

struct Rk45Piece {
    double t0 = 0.0, h = 0.0;  // the substep, in time from the start of the integration
    double c[5][4] = {};       // the coefficients, per component (x, y, u, v)
    double end[4] = {};        // the substep's end state, returned exactly at theta >= 1

    double value(double theta, int q) const {
        if (theta >= 1.0) return end[q];
        return c[0][q] +
               theta * (c[1][q] +
                        (1.0 - theta) * (c[2][q] + theta * (c[3][q] + (1.0 - theta) * c[4][q])));
    }
    // d value / d theta.
    double slope(double theta, int q) const {
        const double a = c[2][q] + theta * (c[3][q] + (1.0 - theta) * c[4][q]);
        const double da = c[3][q] + (1.0 - 2.0 * theta) * c[4][q];
        return c[1][q] + (1.0 - theta) * a + theta * (-a + (1.0 - theta) * da);
    }
};

}  // namespace bedload
