#!/usr/bin/env bash
# Browse a sweep in MLflow's web UI and save a screenshot of its runs table.
#
#   bash benchmarks/browse_check.sh [OUT.png]        # default: docs/mlflow_runs.png
#
# 1. trains a 2-seed sweep of tiny runs (tiny synthetic set, resnet18, 1 epoch) with
#    logger=[csv,mlflow] into a temporary folder (its logs/mlflow store);
# 2. serves `mlflow ui` on 127.0.0.1 over that store;
# 3. opens the experiment's runs table in headless Chromium (Debian: apt-get install -y
#    chromium) and saves the screenshot.
# Needs the ui extra (pip install -e ".[ui]", part of .[dev]). WORK=<dir> keeps the folder.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/mlflow_runs.png}
work=${WORK:-$(mktemp -d)}
mkdir -p "$work"
port=${PORT:-5077}
browser=$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)
[ -n "$browser" ] || { echo "browse_check: no Chromium; apt-get install -y chromium" >&2; exit 2; }

echo "browse_check: a 2-seed sweep into $work"
python src/train.py -m experiment=quickstart seed=1,2 'logger=[csv,mlflow]' \
  data=synthetic "paths.data_dir=$work/data" "paths.log_dir=$work/logs" \
  data.synthetic.n_train_sequences=2 data.synthetic.n_val_sequences=1 data.synthetic.n_test_sequences=1 \
  data.synthetic.frames_per_sequence=2 data.synthetic.eval_frames_per_sequence=2 \
  data.num_workers=0 data.batch_size=2 encoder=resnet18 encoder.weights=null trainer.accelerator=cpu \
  trainer.devices=1 trainer.max_epochs=1 trainer.limit_train_batches=1 trainer.limit_val_batches=1 \
  trainer.limit_test_batches=1 callbacks.progress_bar=null > "$work/sweep.log" 2>&1 \
  || { tail -20 "$work/sweep.log" >&2; exit 1; }

store="sqlite:///$work/logs/mlflow/mlflow.db"
experiment=$(python -c "import sys; from mlflow.tracking import MlflowClient
print(MlflowClient(tracking_uri=sys.argv[1]).get_experiment_by_name('dotloc').experiment_id)" "$store")
echo "browse_check: mlflow ui --backend-store-uri $store --host 127.0.0.1 --port $port"
mlflow ui --backend-store-uri "$store" --host 127.0.0.1 --port "$port" > "$work/ui.log" 2>&1 &
ui=$!
trap 'kill "$ui" 2>/dev/null || true' EXIT
for _ in $(seq 120); do
  curl -fs "http://127.0.0.1:$port/health" > /dev/null 2>&1 && break
  sleep 1
done
curl -fs "http://127.0.0.1:$port/health" > /dev/null || { tail -20 "$work/ui.log" >&2; exit 1; }

url="http://127.0.0.1:$port/#/experiments/$experiment/runs"
echo "browse_check: screenshot of $url"
# virtual time: the page's scripts run until the table is drawn, however slow the machine
timeout 300 "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1600,440 \
  --run-all-compositor-stages-before-draw --virtual-time-budget=15000 --screenshot="$work/screen.png" \
  "$url" > "$work/chromium.log" 2>&1 || { tail -5 "$work/chromium.log" >&2; exit 1; }
python - "$work/screen.png" "$out" <<'PY'
import sys
from PIL import Image
image = Image.open(sys.argv[1]).convert("P", palette=Image.Palette.ADAPTIVE, colors=64)
image.save(sys.argv[2], optimize=True)
PY
echo "browse_check: saved $out ($(wc -c < "$out") bytes)"
