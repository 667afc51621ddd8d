# FailAtlas default answer templates (our own wording).
#
# Every answer starts with its label word followed by a comma ("No, ..." / "Yes, ..."), because
# AHA-style evaluation reads the label as the word before the first comma.
# Placeholders are {name} fields; the names each key may use are listed in
# failgen_core/qa/templates.py (PLACEHOLDERS). Sub-task texts are imperative clauses
# ("pick up the red block"), so they read well after "failed to" / "could not".
name: default
description: >-
  Terse answers name the failure in one short sentence; descriptive answers say what the frames
  show, with measured quantities (the realised offset or angle, what the gripper held, where objects
  ended) and the effect on the sub-task.

success:
  terse: "Yes, it succeeded."
  descriptive: "Yes, the robot managed to {subtask_text}."

after_failure:
  terse: "No, an earlier sub-task had already failed."
  descriptive: "No, the robot could not {subtask_text} because it had already failed to {failed_subtask_text}."

failures:
  grasp:
    terse: "No, the gripper never closed on the {object}."
    descriptive: "No, the gripper reached the {object} but never closed its fingers: {outcome}, so it failed to {subtask_text}."
  slip:
    terse: "No, the {object} slipped out of the gripper."
    descriptive: "No, the gripper let go of the {object} {fail_after_steps} into the motion, once it was off its support: {outcome}, so the robot failed to {subtask_text}."
  translation_x:
    terse: "No, the gripper's target was shifted {distance} along the x axis."
    descriptive: "No, the gripper ended up {distance} {direction} of where it should have been: {outcome}, so it failed to {subtask_text}."
  translation_y:
    terse: "No, the gripper's target was shifted {distance} along the y axis."
    descriptive: "No, the gripper ended up {distance} {direction} of where it should have been next to the {object}: {outcome}, so it failed to {subtask_text}."
  translation_z:
    terse: "No, the gripper's target was shifted {distance} along the z axis."
    descriptive: "No, the gripper went {distance} too far {direction}, to the wrong height for the {object}: {outcome}, so it failed to {subtask_text}."
  rotation_x:
    terse: "No, the gripper's roll was off by {angle}."
    descriptive: "No, the gripper was rolled {angle} {rotation_direction} from the right orientation: {outcome}, so it failed to {subtask_text}."
  rotation_y:
    terse: "No, the gripper's pitch was off by {angle}."
    descriptive: "No, the gripper was pitched {angle} {rotation_direction}, approaching the {object} tilted: {outcome}, so it failed to {subtask_text}."
  rotation_z:
    terse: "No, the gripper's yaw was off by {angle}."
    descriptive: "No, the gripper was turned {angle} {rotation_direction} about the vertical axis, its fingers not lined up with the {object}: {outcome}, so it failed to {subtask_text}."
  no_rotation:
    terse: "No, the gripper did not turn to the new orientation."
    descriptive: "No, the gripper kept the orientation it had for the step \"{previous_subtask}\" instead of turning: {outcome}, so it failed to {subtask_text}."
  wrong_sequence:
    terse: "No, the robot did the steps in the wrong order."
    descriptive: "No, the robot tried to \"{second_subtask}\" before it had done \"{first_subtask}\": {outcome}, so it failed to {subtask_text}."
  wrong_object:
    terse: "No, the robot handled the wrong object."
    descriptive: "No, the robot went for the {alternative} instead of the {original}: {outcome}, so it failed to {subtask_text}."
