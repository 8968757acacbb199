"""The dock panels and dialogs: parameters, progress, accuracy, blend, ensemble, sequence, ground truth."""
