# MLflow (Lightning's MLFlowLogger). Without a tracking URI the store is local: an SQLite
# database under logs/mlflow with the artifacts beside it; browse it with
#   mlflow ui --backend-store-uri sqlite:///logs/mlflow/mlflow.db
# The run is named after its directory (<sweep>/<job> in a multirun) and tagged encoder, loss,
# pd, data, seed and sweep; the L-AP plot and the sample overlays are logged as images.
mlflow:
  _target_: dotloc.training.loggers.make_mlflow_logger
  store_dir: ${paths.log_dir}/mlflow
  tracking_uri: null    # null: the local store above; e.g. http://127.0.0.1:5000 for a server
  experiment_name: dotloc
  run_name: null        # null: the run directory's name
  tags: ${tags}
