"""gmds sequence against a TLS scheduler (loopback), with certificates the test makes itself."""

from __future__ import annotations

import pytest

from gmds_core.cli.main import main

from .conftest import write_scene

SMALL_ARGS = ["--samples", "30", "--levels", "3"]


@pytest.fixture(scope="module")
def tls_cluster(tmp_path_factory):
    """A 1-worker TLS cluster and PEM files of a client certificate it trusts."""
    distributed = pytest.importorskip("distributed")
    pytest.importorskip("cryptography")  # Security.temporary makes a self-signed certificate with it
    security = distributed.Security.temporary()
    folder = tmp_path_factory.mktemp("certs")
    files = {}
    for name, text in (("ca.pem", security.tls_ca_file), ("cert.pem", security.tls_client_cert),
                       ("key.pem", security.tls_client_key)):
        (folder / name).write_text(text)
        files[name] = str(folder / name)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, protocol="tls://",
                                  host="127.0.0.1", security=security, dashboard_address=None) as cluster:
        yield cluster.scheduler_address, files


def test_a_sequence_runs_on_a_tls_scheduler_with_the_certificates_given(tls_cluster, tmp_path):
    address, files = tls_cluster
    assert address.startswith("tls://")
    write_scene(tmp_path, (0.0, 0.3), 0.15)
    out = tmp_path / "out"
    code = main(["sequence", str(tmp_path / "reference.obj"), str(tmp_path / "frames"), "-o", str(out),
                 "--scheduler", address, "--tls-ca-file", files["ca.pem"], "--tls-cert", files["cert.pem"],
                 "--tls-key", files["key.pem"], *SMALL_ARGS])
    assert code == 0
    assert sorted(p.name for p in out.glob("*.npz")) == ["frame-0.npz", "frame-1.npz"]


def test_a_tls_scheduler_without_certificates_is_one_line_saying_what_is_missing(tls_cluster, tmp_path, capsys):
    address, files = tls_cluster
    write_scene(tmp_path, (0.0,), 0.15)
    args = ["sequence", str(tmp_path / "reference.obj"), str(tmp_path / "frames"), "-o", str(tmp_path / "o"),
            *SMALL_ARGS]
    assert main([*args, "--scheduler", address]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is a TLS scheduler: give --tls-ca-file and --tls-cert" in err[0]
    assert main([*args, "--scheduler", address, "--tls-ca-file", str(tmp_path / "nope.pem"),
                 "--tls-cert", files["cert.pem"]]) == 2
    err = capsys.readouterr().err
    assert "--tls-ca-file" in err and "nope.pem: no such file" in err
    assert main([*args, "--tls-cert", files["cert.pem"]]) == 2
    assert "--tls-cert goes with --scheduler tls://ADDRESS" in capsys.readouterr().err
