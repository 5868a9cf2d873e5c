"""make study: the reference study (every algorithm, with and without HER, dense and sparse
reward, several seeds, a fixed budget) redone on the navigation task in the core, with an
Optuna search of each algorithm's main hyper-parameters."""
