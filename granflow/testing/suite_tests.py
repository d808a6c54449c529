"""The conformance suite as a pytest module, collected when ``--granflow-target`` is given
(``pytest --granflow-target=NAME``; ``granflow check-plugin NAME --pytest`` runs this)."""


def test_conformance(granflow_target_case):
    granflow_target_case.run()
