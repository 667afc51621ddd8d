# FailAtlas default answer templates (our own wording).
#
# Every answer starts with its label word followed by a comma ("No, ..." / "Yes, ..."), because
# AHA-style evaluation reads the label as the word before the first comma.
# Placeholders are {name} fields; the names each key may use are listed in
# failgen_core/qa/templates.py (PLACEHOLDERS). Sub-task texts are imperative clauses
# ("pick up the red block"), so they read well after "failed to" / "could not".
name: default
description: >-
  Terse answers name the failure in one short sentence; descriptive answers add what went wrong
  in the scene: distance and direction, angle, objects, timing and the effect on the sub-task.

success:
  terse: "Yes, it succeeded."
  descriptive: "Yes, the robot managed to {subtask_text}."

after_failure:
  terse: "No, an earlier sub-task had already failed."
  descriptive: "No, the robot could not {subtask_text} because it had already failed to {failed_subtask_text}."

failures:
  grasp:
    terse: "No, the gripper never closed on the {object}."
    descriptive: "No, the gripper reached the {object} but never closed its fingers, so it came away empty and failed to {subtask_text}."
  slip:
    terse: "No, the {object} slipped out of the gripper."
    descriptive: "No, the gripper let go of the {object} only {fail_after_steps} into the motion, so the {object} fell and the robot failed to {subtask_text}."
  translation_x:
    terse: "No, the gripper's target was shifted {distance} along the x axis."
    descriptive: "No, the gripper's target was off by {distance} {direction}, so it missed the {object} and failed to {subtask_text}."
  translation_y:
    terse: "No, the gripper's target was shifted {distance} along the y axis."
    descriptive: "No, the gripper stopped {distance} {direction} of where it should have been next to the {object}, so it failed to {subtask_text}."
  translation_z:
    terse: "No, the gripper's target was shifted {distance} along the z axis."
    descriptive: "No, the gripper went {distance} too far {direction}, so it was at the wrong height for the {object} and failed to {subtask_text}."
  rotation_x:
    terse: "No, the gripper's roll was off by {angle}."
    descriptive: "No, the gripper was rolled {angle} {rotation_direction} from the right orientation, so its fingers were misaligned with the {object} and it failed to {subtask_text}."
  rotation_y:
    terse: "No, the gripper's pitch was off by {angle}."
    descriptive: "No, the gripper was pitched {angle} {rotation_direction}, so it approached the {object} at a tilted angle and failed to {subtask_text}."
  rotation_z:
    terse: "No, the gripper's yaw was off by {angle}."
    descriptive: "No, the gripper was turned {angle} {rotation_direction} about the vertical axis, so its fingers were not lined up with the {object} and it failed to {subtask_text}."
  no_rotation:
    terse: "No, the gripper did not turn to the new orientation."
    descriptive: "No, the gripper kept the orientation it had for the step \"{previous_subtask}\" instead of turning, so it was misaligned with the {object} and failed to {subtask_text}."
  wrong_sequence:
    terse: "No, the robot did the steps in the wrong order."
    descriptive: "No, the robot tried to \"{second_subtask}\" before it had done \"{first_subtask}\", so the steps ran out of order and it failed to {subtask_text}."
  wrong_object:
    terse: "No, the robot handled the wrong object."
    descriptive: "No, the robot went for the {alternative} instead of the {original}, so it failed to {subtask_text}."
