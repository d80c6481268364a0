#include "ui/workspace/command_stack.h"

#include "core/error.h"

namespace semap::ui {

void CommandStack::Push(std::unique_ptr<Command> command) {
  SEMAP_CHECK(command != nullptr);
  command->Redo();
  while (steps_.size() > position_) {  // the undone steps can no longer be redone
    bytes_ -= steps_.back()->bytes();
    steps_.pop_back();
  }
  if (clean_ && *clean_ > position_) clean_.reset();
  Command* top = position_ > 0 ? steps_[position_ - 1].get() : nullptr;
  if (top != nullptr && command->merge_key() != 0 && top->merge_key() == command->merge_key()) {
    const std::size_t before = top->bytes();
    if (top->MergeWith(*command)) {
      bytes_ = bytes_ - before + top->bytes();
      // The saved state lay between the merged parts: no step leads back to it.
      if (clean_ == position_) clean_.reset();
      command.reset();
    }
  }
  if (command != nullptr) {
    bytes_ += command->bytes();
    steps_.push_back(std::move(command));
    ++position_;
  }
  while (bytes_ > max_bytes_ && steps_.size() > 1) {
    bytes_ -= steps_.front()->bytes();
    steps_.pop_front();
    --position_;
    ++dropped_;
    if (clean_) clean_ = *clean_ == 0 ? std::nullopt : std::optional<std::size_t>(*clean_ - 1);
  }
  Changed();
}

void CommandStack::Undo() {
  if (!CanUndo()) return;
  steps_[--position_]->Undo();
  Changed();
}

void CommandStack::Redo() {
  if (!CanRedo()) return;
  steps_[position_++]->Redo();
  Changed();
}

std::string CommandStack::UndoName() const {
  return CanUndo() ? steps_[position_ - 1]->name() : std::string();
}

std::string CommandStack::RedoName() const {
  return CanRedo() ? steps_[position_]->name() : std::string();
}

void CommandStack::SetClean() {
  clean_ = position_;
  Changed();
}

void CommandStack::Clear() {
  steps_.clear();
  position_ = 0;
  clean_ = 0;
  bytes_ = 0;
  dropped_ = 0;
  Changed();
}

}  // namespace semap::ui
