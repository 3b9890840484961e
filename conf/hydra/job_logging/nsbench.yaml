# Progress lines to the console without Hydra's timestamp prefix, and to <run dir>/main.log.
version: 1
formatters:
  plain:
    format: '%(message)s'
  file:
    format: '[%(asctime)s][%(levelname)s] %(message)s'
handlers:
  console:
    class: logging.StreamHandler
    formatter: plain
    stream: ext://sys.stdout
  file:
    class: logging.FileHandler
    formatter: file
    filename: ${hydra.runtime.output_dir}/main.log
root:
  level: INFO
  handlers: [console, file]
disable_existing_loggers: false
