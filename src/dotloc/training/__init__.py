"""Training: the LightningModule (:mod:`.module`), config resolution (:mod:`.config`), the
fit-and-test pipeline (:mod:`.pipeline`), run records, loggers and media callbacks."""
