"""bt_search: learn behavior trees by Monte Carlo DAG search over a formal grammar."""
