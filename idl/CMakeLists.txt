mimic_idl_library(mimic_msgs IDL
  common.idl body.idl video.idl devices.idl robot.idl safety.idl)
