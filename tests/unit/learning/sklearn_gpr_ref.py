"""Independent reference for gpr_test.cpp: scikit-learn's GaussianProcessRegressor with fixed
hyperparameters. Reads a text file (see gpr_test.cpp), prints LML, then per query the mean of
every output followed by the predictive std of every output. Exit 3 when sklearn is missing."""
import sys

try:
    import numpy as np
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
except ImportError as e:  # the C++ test skips with this reason
    print("sklearn unavailable:", e)
    sys.exit(3)

with open(sys.argv[1]) as f:
    n, p, m, nq = (int(v) for v in f.readline().split())
    hyp = np.array([float(v) for v in f.readline().split()])
    X = np.array([[float(v) for v in f.readline().split()] for _ in range(n)])
    Y = np.array([[float(v) for v in f.readline().split()] for _ in range(n)])
    Q = np.array([[float(v) for v in f.readline().split()] for _ in range(nq)])
    normalize_x = int(f.readline())

if normalize_x:  # z-score with the training statistics (population std), as the C++ side does
    mu, sd = X.mean(axis=0), X.std(axis=0)
    X, Q = (X - mu) / sd, (Q - mu) / sd
sf2, ell, sn2 = np.exp(hyp[0]), np.exp(hyp[1:1 + p]), np.exp(hyp[1 + p])
if len(sys.argv) > 2 and sys.argv[2] == "fit":  # ML-II with sklearn's own optimiser + restarts
    kernel = (ConstantKernel(sf2, (1e-5, 1e5)) * RBF(ell, (1e-5, 1e5))
              + WhiteKernel(sn2, (1e-5, 1e5)))
    gp = GaussianProcessRegressor(kernel, alpha=0.0, normalize_y=True, n_restarts_optimizer=10,
                                  random_state=0).fit(X, Y)
else:
    kernel = ConstantKernel(sf2, "fixed") * RBF(ell, "fixed") + WhiteKernel(sn2, "fixed")
    gp = GaussianProcessRegressor(kernel, alpha=0.0, optimizer=None, normalize_y=True).fit(X, Y)
mean, std = gp.predict(Q, return_std=True)
np.set_printoptions(precision=17)
print(repr(float(gp.log_marginal_likelihood_value_)))
for i in range(nq):
    print(" ".join(repr(float(v)) for v in mean[i]), " ".join(repr(float(v)) for v in std[i]))
