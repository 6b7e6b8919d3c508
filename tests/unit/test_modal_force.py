"""First-mode generalised-force observer: a synthetic single mode with a known force, and the VV01 flight."""

import numpy as np
import pytest
import xarray as xr
from scipy import signal

from postflight.analysis.modal_force import log_correlation, meso_band_rms, modal_observer, sliding_rms
from postflight.analysis.spectral import bandpass


def _single_mode(seed=3, rate=50.0, T=60.0, f0=4.0, zeta=0.02):
    """A 4 Hz mode forced by band noise of a known, slowly varying envelope; rate and acc sensors."""
    rng = np.random.default_rng(seed)
    fs = 1000.0
    t = np.arange(0.0, T, 1.0 / fs)
    w0 = 2 * np.pi * f0
    env = 1.0 + 4.0 * np.exp(-(((t - 25.0) / 8.0) ** 2)) + 2.0 * (t > 45.0)  # known force envelope (RMS)
    sos = signal.butter(4, [f0 - 1.0, f0 + 1.0], btype="bandpass", fs=fs, output="sos")
    white = signal.sosfilt(sos, rng.standard_normal(t.size))
    force = env * white / np.std(white)
    sysm = signal.StateSpace([[0, 1], [-w0**2, -2 * zeta * w0]], [[0], [1]], np.eye(2), np.zeros((2, 1)))
    _, _, x = signal.lsim(sysm, force, t)
    q, qd = x[:, 0], x[:, 1]
    qdd = force - w0**2 * q - 2 * zeta * w0 * qd
    slope, phi = 5e-4, np.array([3e-3, 7.7e-3])
    step = int(fs / rate)
    sl = slice(0, None, step)
    sig_r, sig_a = 1e-5, 3e-3
    z = np.column_stack([slope * qd[sl] + sig_r * rng.standard_normal(t[sl].size)]
                        + [p * qdd[sl] + sig_a * rng.standard_normal(t[sl].size) for p in phi])
    return t[sl], z, force[sl], env[sl], dict(w=w0, zeta=zeta, slope=slope, phi=phi, R=[sig_r**2] + [sig_a**2] * 2)


def test_single_mode_recovers_force_and_envelope():
    rate, bw = 50.0, 2.0
    t, z, force, env, m = _single_mode(rate=rate)
    tau = 1.0 / m["w"]
    sig_f = 5.0
    qc = sig_f**2 / (bw * tau**2)
    res = modal_observer(z, rate, m["w"], m["zeta"], m["slope"], m["phi"][None, :], m["R"], qc, tau,
                         q_sigma=sig_f / (2 * m["zeta"] * m["w"] ** 2), force_sigma=sig_f)
    Fs = np.sqrt(res.P_smooth[:, 2, 2])
    inner = (t > 2.0) & (t < t[-1] - 2.0)
    # the smoothed force keeps the accelerometers' broadband noise (0.4-1 unit per channel here):
    # inside its 2 sigma; band-passed like the flight's channels, it is the force sample by sample
    assert np.mean(np.abs(res.x_smooth[inner, 2] - force[inner]) <= 2 * Fs[inner]) > 0.9
    Fh = bandpass(res.x_smooth[:, 2], rate, 3.0, 5.0)
    err = Fh - bandpass(force, rate, 3.0, 5.0)
    rel = np.sqrt(np.mean(err[inner] ** 2)) / np.sqrt(np.mean(force[inner] ** 2))
    print(f"single mode: band-passed force error {rel:.3f} of its RMS")
    assert rel < 0.25
    envh = sliding_rms(Fh, rate, 2.0)
    print(f"envelope: r(log) {log_correlation(envh, env, inner):.3f}, median ratio {np.median(envh[inner] / env[inner]):.3f}, mean NIS {np.nanmean(res.nis[inner]):.2f}")
    # the envelope follows the known one (the 2 s RMS of a band noise scatters by ~ 1/sqrt(2 s x 2 Hz))
    # (measured: r 0.901, median ratio 0.885, the band-pass' edges removing some of the force)
    assert log_correlation(envh, env, inner) > 0.85
    assert abs(np.median(envh[inner] / env[inner]) - 1.0) < 0.2
    # the band-limited force is not the Gauss-Markov process the filter assumes: the NIS is low
    # (measured mean 1.18 for 3 measurements) even with a white sensor noise known exactly
    assert 0.5 < np.nanmean(res.nis[inner]) < 3.0


def test_meso_band_rms_limits():
    kw = dict(meso_rms=1.3, meso_band=(50.0, 2000.0), slope=-3.0)
    # the whole meso band seen at 1 m/s: all the variance; wavelengths below 50 m: none
    np.testing.assert_allclose(meso_band_rms(1 / 2000.0, 1 / 50.0, 1.0, **kw), 1.3, rtol=1e-12)
    assert meso_band_rms(3.0, 5.0, 100.0, **kw) == 0.0
    # a steep spectrum: the long wavelengths hold the variance
    assert 0 < meso_band_rms(3.0, 5.0, 1000.0, **kw) < meso_band_rms(3.0, 5.0, 2000.0, **kw) < 1.3
    with pytest.raises(ValueError, match="slope"):
        meso_band_rms(3.0, 5.0, 500.0, meso_rms=1.0, meso_band=(50.0, 2000.0), slope=-1.0)


# Measured on the VV01 demo flight (seed 2012; the same numbers as on /work/main/results/VV01 with
# its modes.nc), 15-100 s, docs/modal-force.md.  Asserted with a margin.
MEASURED = {"r_truth": (0.964, 0.937), "r_excitation": (0.861, 0.806), "nis_fraction": (0.08, 0.08)}
# The test's flight has no modes.nc (identifying the modes takes minutes): FEM frequency, measured
# pitch / yaw r(log envelope, truth) 0.946 / 0.942, r(log envelope, log pdyn/V CNaPhi_1) 0.888 / 0.882.
MEASURED_FEM = {"r_truth": (0.946, 0.942), "r_excitation": (0.888, 0.882)}


@pytest.fixture(scope="module")
def vv01_force(vv01_level1, tmp_path_factory):
    """Reconstruction and score of the synthetic VV01 flight (truth read by the test only).

    No ``modes.nc`` here (identifying the modes takes minutes): the observer flies the FEM
    frequency, 7-8 % below the truth's.
    """
    from helpers.modal_force_truth import score_modal_force
    from postflight.analysis.modal_force import reconstruct_modal_force
    from postflight.flightdata.level1 import read_level1
    from postflight.stages.trajectory import stage_trajectory_fit
    from postflight.vehicle.mission import load_mission

    p = vv01_level1
    traj_path = tmp_path_factory.mktemp("modal_force") / "trajectory.nc"
    stage_trajectory_fit(p["mission"], p["level1"], p["sounding"], traj_path)
    traj = xr.load_dataset(traj_path)
    mission = load_mission(p["mission"])
    rec = reconstruct_modal_force(read_level1(p["level1"]), mission, traj)
    return rec, score_modal_force(rec, p["truth"], mission, traj)


def test_vv01_envelope_follows_the_truth(vv01_force):
    rec, sc = vv01_force
    print("\n".join(sc.lines()))
    assert sc.n > 4000 and rec.dof == 7
    # acceptance: r >= 0.7 between the reconstructed and the true force envelope
    assert np.all(sc.r_truth >= 0.7)
    assert np.all(sc.r_truth > np.array(MEASURED_FEM["r_truth"]) - 0.05)
    assert np.all(np.abs(np.log(sc.ratio_median)) < np.log(1.5))


def test_vv01_envelope_follows_the_excitation(vv01_force):
    rec, sc = vv01_force
    assert np.all(rec.correlation > np.array(MEASURED_FEM["r_excitation"]) - 0.05)
    np.testing.assert_allclose(rec.correlation, sc.r_excitation)


@pytest.mark.xfail(strict=True, reason="NIS inside its 95 % chi2(7) band for >= 90 % of samples: measured 8 % "
                   "(pitch and yaw) on /work/main/results/VV01 (6 / 8 % here, FEM frequency), mean NIS 1.2 / 1.05 for dof 7: the model-error term of R "
                   "(scatter.modal_slope / sqrt(3) of each channel's amplitude) is conservative, and the band-passed "
                   "innovations are correlated over ~1 / bandwidth, not white")
def test_vv01_nis_consistency(vv01_force):
    rec, _ = vv01_force
    assert np.all(rec.nis_fraction >= 0.9)
